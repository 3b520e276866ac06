// Tilt correction at rest (thesis §4.4.1, (4-19)..(4-26)): the averaged
// specific force gives the third row of C, [c_xZ c_yZ c_zZ] = Ā/‖Ā‖. One
// quaternion component is held, the pair it belongs to ({q0,q3} or {q1,q2},
// (4-22)) is completed, and the other two follow from (4-19), (4-20). Each of
// the four components is tried in turn; candidates that cannot satisfy (4-22)
// are discarded and the one with the least RMS change is kept. Heading is
// kept as far as the geometry allows. Used by Rule 4-2 and Rule 5-3.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace fastrack::fusion {

/// q tool -> fixed; `mean_specific_force` in the tool frame (any positive scale).
Eigen::Quaterniond correct_tilt(const Eigen::Quaterniond& q,
                                const Eigen::Vector3d& mean_specific_force);

} // namespace fastrack::fusion
