// Speed lists: the speeds a table or an evaluation job runs at (--speeds), and the folder that
// holds the policy learned at one speed.
#pragma once

#include <string>
#include <vector>

namespace gaitlab {

/// Most speeds one list may hold: a table learns one policy per speed (minutes each) and an
/// evaluation runs several policies per speed, so a longer list is a typo (e.g. a step of 1e-9).
constexpr int kMaxSpeeds = 1000;

/// Speeds from "FIRST:LAST:STEP" (LAST included when on the step; every speed rounded to 1e-9 m/s,
/// so 0.3 is the double 0.3) or "a,b,c" (m/s, each in [0, 3], ascending, distinct, at most
/// kMaxSpeeds).  Errors name `option` (e.g. "--speeds").
std::vector<double> ParseSpeedList(const std::string& text, const std::string& option);

/// ROOT/speed_V.VV: the folder of the policy learned at `speed` in a table run (gaitlab table
/// writes DIR/policies/speed_V.VV/, gaitlab evaluate --direct reads DIR/speed_V.VV/).
std::string SpeedDir(const std::string& root, double speed);

}  // namespace gaitlab
