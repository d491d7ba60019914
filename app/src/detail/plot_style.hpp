#pragma once
// The look of saunter's figures: the Okabe-Ito colours (distinguishable with the common colour-vision
// deficiencies), one fixed colour per controller family, period, attractor and basin label, so a
// controller has the same colour in every figure; axis labels with units by column name.
#include <string>

namespace saunter::app::detail {

namespace okabe_ito {
inline constexpr const char* black = "#000000";
inline constexpr const char* orange = "#E69F00";
inline constexpr const char* sky_blue = "#56B4E9";
inline constexpr const char* bluish_green = "#009E73";
inline constexpr const char* yellow = "#F0E442";
inline constexpr const char* blue = "#0072B2";
inline constexpr const char* vermillion = "#D55E00";
inline constexpr const char* reddish_purple = "#CC79A7";
}  // namespace okabe_ito

/// passive black, energy:... orange, energy-best... vermillion, policy:... blue, linear:... bluish
/// green, torque:... reddish purple; any other name a colour chosen by a hash of the name.
std::string controller_colour(const std::string& controller);
/// How a figure names a controller: policy and linear-feedback files by their file name alone
/// ("policy:data/policies/p.json" -> "policy:p.json"), other names as they are.
std::string controller_label(const std::string& controller);
/// Learning-study presets: ddpg blue, apex-2 orange, apex-4 bluish green, apex-6 vermillion,
/// others by hash.
std::string preset_colour(const std::string& preset);
/// Gait period p: 1 blue, 2 vermillion, 4 bluish green, 8 reddish purple, 16 orange, 32 sky blue,
/// others (3, 5, ...) by a hash of p.
std::string period_colour(long period);
/// Basin maps: attractor k (1-based) cycles through blue, vermillion, bluish green, reddish purple,
/// orange, sky blue; the other labels are walking yellow, fell light grey, outside dark grey,
/// invalid black.
std::string attractor_colour(long id);
std::string basin_label_colour(const std::string& label);
/// How many attractors have colours of their own before attractor_colour repeats.
inline constexpr long kAttractorColours = 6;

/// "#RRGGBB" as the integer gnuplot takes for `lc rgb variable` and rgbimage components.
long rgb_value(const std::string& hex);

/// The axis label of a column, with its unit ("slope φ [rad]", "θ̇₁ [rad/s]", "hip torque u [N m]");
/// `model` chooses scaled units for the simplest walker (time in √(l/g)). Unknown columns are
/// labelled by their name.
std::string axis_label(const std::string& column, const std::string& model);

}  // namespace saunter::app::detail
