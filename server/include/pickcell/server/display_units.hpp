#pragma once
// Values as the server shows them to people (the console, the stream): SI
// inside, kPa at this edge.

#include <cmath>

namespace pickcell::server {

/// A vacuum level in kPa to two decimals: 10 Pa is finer than the sensors'
/// noise, and it keeps stream frames and stored traces short on the wire.
inline double kpa_for_display(double pa) { return std::round(pa / 10.0) / 100.0; }

}  // namespace pickcell::server
