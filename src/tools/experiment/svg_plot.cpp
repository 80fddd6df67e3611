#include "tools/experiment/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <vector>

#include "tools/experiment/experiment.h"

namespace rl {

namespace {

// Okabe-Ito colours: distinguishable with the common colour-vision deficiencies.
const char* const kColours[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000", "#F0E442"};
constexpr int kColourCount = sizeof kColours / sizeof kColours[0];

std::string escaped(const std::string& s) {
    std::string out;
    for (char c : s) {
        switch (c) {
            case '<':
                out += "&lt;";
                break;
            case '>':
                out += "&gt;";
                break;
            case '&':
                out += "&amp;";
                break;
            case '"':
                out += "&quot;";
                break;
            default:
                out += c;
        }
    }
    return out;
}

std::string number(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.4g", v);
    return b;
}

std::string coord(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.2f", v);
    return b;
}

// One axis: data range to pixels, and where its ticks go.
struct Axis {
    bool log = false;
    double lo = 0, hi = 1;        // in data units (log axes: powers of ten)
    double pixLo = 0, pixHi = 1;  // pixels of lo and hi
    std::vector<double> major, minor;

    bool drawable(double v) const { return std::isfinite(v) && (!log || v > 0); }
    double pixel(double v) const {
        const double t =
            log ? (std::log10(v) - std::log10(lo)) / (std::log10(hi) - std::log10(lo)) : (v - lo) / (hi - lo);
        return pixLo + t * (pixHi - pixLo);
    }
};

// [mn, mx] with a little room; major ticks at the decades inside (every few when there are many), and at
// 2 and 5 times them as well when fewer than two decades fall inside; minor ticks at 2..9.
void logTicks(Axis& a, double mn, double mx) {
    if (mx <= mn) mn /= 2, mx *= 2;
    const double room = std::pow(mx / mn, 0.04);
    a.lo = mn / room;
    a.hi = mx * room;
    const int d0 = (int)std::floor(std::log10(a.lo)), d1 = (int)std::ceil(std::log10(a.hi));
    const int inside = int(std::floor(std::log10(a.hi))) - int(std::ceil(std::log10(a.lo))) + 1;
    const int step = std::max(1, (d1 - d0 + 7) / 8);
    auto in = [&](double v) { return v >= a.lo * (1 - 1e-9) && v <= a.hi * (1 + 1e-9); };
    for (int d = d0; d <= d1; ++d) {
        const double p = std::pow(10.0, d);
        if (d % step == 0 && in(p)) a.major.push_back(p);
        for (int m = 2; m <= 9 && step == 1; ++m) {
            if (!in(m * p)) continue;
            if (inside < 2 && (m == 2 || m == 5))
                a.major.push_back(m * p);
            else
                a.minor.push_back(m * p);
        }
    }
}

// "Nice" linear ticks (steps of 1, 2 or 5 times a power of ten), about six of them.
void linearTicks(Axis& a, double mn, double mx) {
    if (mx <= mn) {
        const double pad = mn == 0 ? 1 : std::fabs(mn) * 0.1;
        mn -= pad;
        mx += pad;
    }
    const double raw = (mx - mn) / 6, mag = std::pow(10.0, std::floor(std::log10(raw)));
    const double step = raw / mag < 1.5 ? mag : raw / mag < 3.5 ? 2 * mag : raw / mag < 7.5 ? 5 * mag : 10 * mag;
    a.lo = std::floor(mn / step) * step;
    a.hi = std::ceil(mx / step) * step;
    for (double t = a.lo; t <= a.hi + step * 1e-6; t += step) a.major.push_back(std::fabs(t) < step * 1e-9 ? 0 : t);
}

void fit(Axis& a, std::vector<double> values) {
    values.erase(std::remove_if(values.begin(), values.end(), [&](double v) { return !a.drawable(v); }), values.end());
    if (values.empty()) values = a.log ? std::vector<double>{1, 10} : std::vector<double>{0, 1};
    const auto [mn, mx] = std::minmax_element(values.begin(), values.end());
    if (a.log)
        logTicks(a, *mn, *mx);
    else
        linearTicks(a, *mn, *mx);
}

// A log axis's tick label: 10^k as a number while short (0.01, 1000), else with a superscript.
std::string tickLabel(const Axis& a, double v) {
    if (!a.log) return escaped(number(v));
    const int k = (int)std::lround(std::log10(v));
    if (std::fabs(std::log10(v) - k) > 1e-6 || (k >= -2 && k <= 3)) return number(v);
    return "10<tspan dy=\"-6\" font-size=\"9\">" + std::to_string(k) + "</tspan>";
}

bool hasSpread(const FigureSeries& s) { return s.yLow.size() == s.x.size() && s.yHigh.size() == s.x.size(); }

}  // namespace

std::string svgPlot(const ExperimentFigure& f, int width, int height) {
    const double left = 72, right = 16, top = f.title.empty() ? 16 : 36, bottom = 52;
    Axis x, y;
    x.log = f.logX;
    y.log = f.logY;
    std::vector<double> xs, ys;
    for (const FigureSeries& s : f.series) {
        xs.insert(xs.end(), s.x.begin(), s.x.end());
        ys.insert(ys.end(), s.y.begin(), s.y.end());
        if (hasSpread(s)) {
            ys.insert(ys.end(), s.yLow.begin(), s.yLow.end());
            ys.insert(ys.end(), s.yHigh.begin(), s.yHigh.end());
        }
    }
    fit(x, xs);
    fit(y, ys);
    x.pixLo = left;
    x.pixHi = width - right;
    y.pixLo = height - bottom;
    y.pixHi = top;

    std::ostringstream o;
    o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
      << "\" viewBox=\"0 0 " << width << " " << height << "\" font-family=\"sans-serif\" font-size=\"11\">\n";
    o << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
    if (!f.title.empty())
        o << "<text x=\"" << width / 2 << "\" y=\"22\" text-anchor=\"middle\" font-size=\"14\" font-weight=\"bold\">"
          << escaped(f.title) << "</text>\n";
    // Grid and ticks.
    for (double t : x.minor)
        if (t > x.lo && t < x.hi)
            o << "<line x1=\"" << coord(x.pixel(t)) << "\" x2=\"" << coord(x.pixel(t)) << "\" y1=\"" << y.pixLo
              << "\" y2=\"" << y.pixHi << "\" stroke=\"#f0f0f0\"/>\n";
    for (double t : y.minor)
        if (t > y.lo && t < y.hi)
            o << "<line y1=\"" << coord(y.pixel(t)) << "\" y2=\"" << coord(y.pixel(t)) << "\" x1=\"" << x.pixLo
              << "\" x2=\"" << x.pixHi << "\" stroke=\"#f0f0f0\"/>\n";
    for (double t : x.major) {
        const std::string p = coord(x.pixel(t));
        o << "<line x1=\"" << p << "\" x2=\"" << p << "\" y1=\"" << y.pixLo << "\" y2=\"" << y.pixHi
          << "\" stroke=\"#d8d8d8\"/>\n";
        o << "<text x=\"" << p << "\" y=\"" << y.pixLo + 16 << "\" text-anchor=\"middle\">" << tickLabel(x, t)
          << "</text>\n";
    }
    for (double t : y.major) {
        const std::string p = coord(y.pixel(t));
        o << "<line y1=\"" << p << "\" y2=\"" << p << "\" x1=\"" << x.pixLo << "\" x2=\"" << x.pixHi
          << "\" stroke=\"#d8d8d8\"/>\n";
        o << "<text x=\"" << x.pixLo - 6 << "\" y=\"" << p << "\" dy=\"4\" text-anchor=\"end\">" << tickLabel(y, t)
          << "</text>\n";
    }
    o << "<rect x=\"" << x.pixLo << "\" y=\"" << y.pixHi << "\" width=\"" << x.pixHi - x.pixLo << "\" height=\""
      << y.pixLo - y.pixHi << "\" fill=\"none\" stroke=\"#444\"/>\n";
    o << "<text x=\"" << (x.pixLo + x.pixHi) / 2 << "\" y=\"" << height - 14 << "\" text-anchor=\"middle\">"
      << escaped(f.xLabel) << "</text>\n";
    o << "<text transform=\"translate(16 " << (y.pixLo + y.pixHi) / 2 << ") rotate(-90)\" text-anchor=\"middle\">"
      << escaped(f.yLabel) << "</text>\n";

    // Series, clipped to the plot area.
    // (4 px beyond the frame, so that markers on it stay whole.)
    o << "<clipPath id=\"clip-" << escaped(f.id) << "\"><rect x=\"" << x.pixLo - 4 << "\" y=\"" << y.pixHi - 4
      << "\" width=\"" << x.pixHi - x.pixLo + 8 << "\" height=\"" << y.pixLo - y.pixHi + 8
      << "\"/></clipPath>\n<g clip-path=\"url(#clip-" << escaped(f.id) << ")\">\n";
    bool anyPoint = false;
    for (size_t si = 0; si < f.series.size(); ++si) {
        const FigureSeries& s = f.series[si];
        const char* colour = kColours[si % kColourCount];
        const size_t n = std::min(s.x.size(), s.y.size());
        if (hasSpread(s)) {
            // The band between yLow and yHigh over each run of drawable points; lone points get error bars.
            for (size_t i = 0; i < n;) {
                auto ok = [&](size_t k) {
                    return x.drawable(s.x[k]) && y.drawable(s.yLow[k]) && y.drawable(s.yHigh[k]);
                };
                if (!ok(i)) {
                    ++i;
                    continue;
                }
                size_t j = i;
                while (j + 1 < n && ok(j + 1)) ++j;
                if (j == i) {
                    const std::string px = coord(x.pixel(s.x[i]));
                    o << "<line x1=\"" << px << "\" x2=\"" << px << "\" y1=\"" << coord(y.pixel(s.yLow[i]))
                      << "\" y2=\"" << coord(y.pixel(s.yHigh[i])) << "\" stroke=\"" << colour
                      << "\" stroke-width=\"1.5\"/>\n";
                } else {
                    o << "<polygon fill=\"" << colour << "\" fill-opacity=\"0.18\" stroke=\"none\" points=\"";
                    for (size_t k = i; k <= j; ++k)
                        o << coord(x.pixel(s.x[k])) << "," << coord(y.pixel(s.yHigh[k])) << " ";
                    for (size_t k = j + 1; k-- > i;)
                        o << coord(x.pixel(s.x[k])) << "," << coord(y.pixel(s.yLow[k])) << " ";
                    o << "\"/>\n";
                }
                i = j + 1;
            }
        }
        std::string path;
        bool pen = false;
        for (size_t i = 0; i < n; ++i) {
            if (!x.drawable(s.x[i]) || !y.drawable(s.y[i])) {
                pen = false;
                continue;
            }
            path += (pen ? " L" : " M") + coord(x.pixel(s.x[i])) + "," + coord(y.pixel(s.y[i]));
            pen = true;
            anyPoint = true;
        }
        if (path.empty()) continue;
        o << "<path class=\"series\" data-label=\"" << escaped(s.label) << "\" d=\"" << path
          << "\" fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"2\"/>\n";
        for (size_t i = 0; i < n; ++i)
            if (x.drawable(s.x[i]) && y.drawable(s.y[i]))
                o << "<circle cx=\"" << coord(x.pixel(s.x[i])) << "\" cy=\"" << coord(y.pixel(s.y[i]))
                  << "\" r=\"2.5\" fill=\"" << colour << "\"/>\n";
    }
    o << "</g>\n";
    if (!anyPoint)
        o << "<text x=\"" << (x.pixLo + x.pixHi) / 2 << "\" y=\"" << (y.pixLo + y.pixHi) / 2
          << "\" text-anchor=\"middle\" fill=\"#888\">no data</text>\n";

    // Legend, top right inside the plot.
    if (!f.series.empty()) {
        size_t longest = 0;
        for (const FigureSeries& s : f.series) longest = std::max(longest, s.label.size());
        const double w = 30 + 6.2 * longest, h = 8 + 16.0 * f.series.size();
        const double lx = x.pixHi - w - 8, ly = y.pixHi + 8;
        o << "<g class=\"legend\"><rect x=\"" << coord(lx) << "\" y=\"" << coord(ly) << "\" width=\"" << coord(w)
          << "\" height=\"" << coord(h) << "\" fill=\"white\" fill-opacity=\"0.85\" stroke=\"#bbb\"/>\n";
        for (size_t si = 0; si < f.series.size(); ++si) {
            const double cy = ly + 12 + 16.0 * si;
            o << "<line x1=\"" << coord(lx + 6) << "\" x2=\"" << coord(lx + 22) << "\" y1=\"" << coord(cy) << "\" y2=\""
              << coord(cy) << "\" stroke=\"" << kColours[si % kColourCount] << "\" stroke-width=\"2\"/>";
            o << "<text x=\"" << coord(lx + 26) << "\" y=\"" << coord(cy + 4) << "\">" << escaped(f.series[si].label)
              << "</text>\n";
        }
        o << "</g>\n";
    }
    o << "</svg>\n";
    return o.str();
}

}  // namespace rl
