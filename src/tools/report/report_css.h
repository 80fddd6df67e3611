// The report page's style sheet (inline: the page works offline, without external URLs).
#pragma once

namespace rl {

inline constexpr const char* kReportCss = R"css(
:root { --fg: #1d2330; --muted: #5b6474; --line: #dde1e8; --bg: #f6f7f9; --pass: #1a7f37; --fail: #c62828; }
* { box-sizing: border-box; }
body { margin: 0; font: 15px/1.5 system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; color: var(--fg);
       background: var(--bg); }
header { background: #1d2330; color: white; padding: 18px 32px; }
header h1 { margin: 0 0 6px; font-size: 22px; font-weight: 600; }
nav a { color: #9ec5ff; margin-right: 14px; text-decoration: none; }
main { max-width: 1280px; margin: 0 auto; padding: 12px 32px 48px; }
section { background: white; border: 1px solid var(--line); border-radius: 8px; padding: 8px 24px 24px;
          margin: 20px 0; }
h2 { font-size: 21px; margin: 14px 0 2px; }
h2 small { font-weight: 400; color: var(--muted); }
h3 { font-size: 16px; margin: 22px 0 8px; }
p.thesis { color: var(--muted); margin: 0 0 12px; }
table { border-collapse: collapse; margin: 6px 0; font-size: 14px; }
th, td { padding: 4px 10px; border-bottom: 1px solid var(--line); text-align: left; vertical-align: top; }
table.data th { background: #eef1f5; }
table.data tr:nth-child(even) td { background: #fafbfc; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
td.na { color: #aaa; text-align: center; }
th.thesis, td[data-thesis] { background: #fff8e1 !important; }
table.kv th { color: var(--muted); font-weight: 500; width: 11em; }
table.kv td { font-family: ui-monospace, monospace; font-size: 13px; word-break: break-all; }
p.note { color: var(--muted); font-size: 13px; max-width: 60em; }
ul.claims { list-style: none; padding: 0; }
ul.claims li { margin: 4px 0; }
.badge { display: inline-block; min-width: 4.2em; text-align: center; border-radius: 10px; color: white;
         font-size: 12px; font-weight: 600; padding: 1px 8px; margin-right: 6px; }
li.pass .badge { background: var(--pass); }
li.fail .badge { background: var(--fail); }
.detail { color: var(--muted); font-size: 13px; }
.row, .crops { display: flex; flex-wrap: wrap; gap: 12px; align-items: flex-start; margin: 8px 0; }
figure { margin: 0; }
figure.blank { width: 256px; }
pre#errors:empty { display: none; }
pre#errors { color: var(--fail); }
figure img { display: block; width: 256px; height: auto; border: 1px solid var(--line); image-rendering: auto; }
figure img.crop, figure img.diff { image-rendering: pixelated; }
figure img.crop { width: 128px; }
figure.plot img { width: 720px; max-width: 100%; }
figcaption { font-size: 13px; color: var(--muted); margin-top: 3px; max-width: 256px; }
figure.plot figcaption { max-width: none; }
.crops .why { width: 110px; font-size: 12px; color: var(--muted); }
.bar { display: flex; align-items: center; gap: 8px; font-size: 13px; color: var(--muted); }
.bar img { border: 1px solid var(--line); }
)css";

}  // namespace rl
