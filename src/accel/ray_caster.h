// The one ray-caster factory (--accel): every integrator gets its ray caster
// here, built over a scene view and owned for as long as the integrator lives.
// Integrators are templates over the tracer type (EmbreeTracer, BvhTracer), so
// the choice is made once, by makeOverRayCaster, not per ray.
#pragma once

#include <cstdint>
#include <memory>
#include <utility>

#include "accel/accel_kind.h"
#include "accel/bvh_builder.h"
#include "accel/embree_tracer.h"

namespace rl {

class RayCaster {
 public:
    RayCaster(const SceneView& view, Accel accel) : accel_(accel) {
        if (accel == Accel::Embree)
            embree_ = std::make_unique<EmbreeScene>(view);
        else
            bvh_ = std::make_unique<Bvh>(buildBvh(view));
    }
    Accel accel() const { return accel_; }
    // f(tracer) with the tracer of this ray caster's type.
    template <class F>
    decltype(auto) visit(F&& f) const {
        if (accel_ == Accel::Embree) return f(embree_->tracer());
        return f(BvhTracer{bvh_->view()});
    }

 private:
    Accel accel_;
    std::unique_ptr<EmbreeScene> embree_;
    std::unique_ptr<Bvh> bvh_;
};

// Impl<Tracer> constructed as Impl<Tracer>(tracer, args...) over a ray caster of kind `accel`, which the
// returned object owns (it is built first and destroyed last).
template <class Base, template <class> class Impl, class... Args>
std::unique_ptr<Base> makeOverRayCaster(const SceneView& view, Accel accel, Args&&... args) {
    auto caster = std::make_unique<RayCaster>(view, accel);
    const RayCaster& c = *caster;
    return c.visit([&](auto tracer) -> std::unique_ptr<Base> {
        using Owned = Impl<decltype(tracer)>;
        struct Owning : Owned {
            std::unique_ptr<RayCaster> owner;
            Owning(std::unique_ptr<RayCaster> o, decltype(tracer) t, Args&&... a)
                : Owned(t, std::forward<Args>(a)...), owner(std::move(o)) {}
        };
        return std::make_unique<Owning>(std::move(caster), tracer, std::forward<Args>(args)...);
    });
}

}  // namespace rl
