#pragma once
// The reference core every modelled cost is expressed on. Common, not rank: the ranks charge
// compute in its flops (compute_charge) and the platform generators give each host its speed
// relative to it (platform_model).

namespace gisim {

// Speed, in flop/s, of the reference core on which every modelled cost is expressed. Platform
// generators give each host its speed relative to this reference.
constexpr double kReferenceCoreFlops = 1e9;

}  // namespace gisim
