#pragma once
/// @file limits.hpp
/// Every range and length limit of a plan request, in one place. The validator
/// (validate.hpp), the JSON reader (io) and the DDS mapping (transport/dds) take them from
/// here; docs/request.md and docs/protocol.md list them with their messages.
///
/// Why these numbers: inside them the problem stays numerically meaningful. A state of 1e6
/// weighted by 1e8 costs 1e20 a step and 1e24 over the longest horizon, its derivatives stay
/// as far from overflow, and Euler steps of at most 100 s at controls of at most 1e6 keep every
/// iterate finite. Outside them (a period of 1e300 s, a weight of 1e308) a solver meets
/// infinities and NaNs and can only fail; such a request is invalid, not an internal error.
/// The parameters of each model have their ranges beside their defaults, in the model
/// (ModelInfo::param_ranges; docs/models.md), since the types layer does not know the models.

#include <cstddef>
#include <string>
#include <string_view>

namespace tlqr {

/// A closed range [min, max].
struct Range {
  double min;
  double max;
  constexpr bool Contains(double v) const { return v >= min && v <= max; }  // false for NaN
};

// --- Lengths (bytes) of the strings of a request ------------------------------------------

/// model, solver, initial_guess, replan_metric, angle_error, integrator and every
/// model_params name.
inline constexpr std::size_t kMaxNameLength = 64;
/// client_id, request_id, target_server (and a server's own id): the wire only.
inline constexpr std::size_t kMaxIdLength = 128;
/// Entries of model_params (no model has more than a few parameters).
inline constexpr std::size_t kMaxModelParams = 16;

// --- Counts ---------------------------------------------------------------------------

/// A model defined in the request (docs/models.md "Models defined in the request"): at most
/// this many states, controls and parameters, characters per expression and tokens
/// (numbers, names, operators) per expression; after differentiation the compiled
/// evaluation (step, first and second derivatives, common terms shared) has at most
/// kMaxCompiledNodes operations.
inline constexpr int kMaxDefinedStates = 16;
inline constexpr int kMaxDefinedControls = 8;
inline constexpr int kMaxDefinedParameters = 32;
inline constexpr std::size_t kMaxExpressionLength = 2000;
inline constexpr int kMaxExpressionNodes = 400;
inline constexpr int kMaxCompiledNodes = 200000;
/// The rk4 step of a defined model (its four stages written out) has at most this many
/// terms before it is differentiated (about 0.1 ms of compiling per term: a few seconds at
/// most; without the bound the stages grow exponentially with how often states appear).
inline constexpr int kMaxRk4StepTerms = 25000;
/// Largest horizon a request may ask for (memory and time stay bounded).
inline constexpr int kMaxHorizon = 5000;
/// Largest number of initial guesses a request may ask for.
inline constexpr int kMaxStarts = 256;
/// Largest number of obstacles a request may carry.
inline constexpr int kMaxObstacles = 256;
/// Largest max_iterations a request may ask for.
inline constexpr int kMaxIterationsLimit = 100000;

// --- Numbers ---------------------------------------------------------------------------

/// Every state entry: start, goal, warm_start.states, finite state bounds (x_min, x_max may
/// also be -inf / +inf: no bound), obstacle centers.
inline constexpr double kMaxAbsState = 1e6;
/// Every control entry: u_min, u_max (always finite), warm_start.controls.
inline constexpr double kMaxAbsControl = 1e6;
/// warm_start.multipliers (a previous solve's, up to weight x state: 1e14).
inline constexpr double kMaxAbsMultiplier = 1e15;
/// Every entry of the weights Q, R, Qf, Wx, Wu (magnitude; the definiteness rules apply too).
inline constexpr double kMaxAbsWeight = 1e8;
/// dt, seconds.
inline constexpr Range kDtRange{1e-6, 100.0};
/// obstacles[i].radius: > 0 and at most this (length).
inline constexpr double kMaxRadius = 1e6;
/// obstacle_margin: >= 0 and at most this (length).
inline constexpr double kMaxMargin = 1e6;
/// replan_threshold: > 0 and at most this (euclidean; mahalanobis: below 1).
inline constexpr double kMaxReplanThreshold = 1e6;
/// deadline_ms: > 0 and at most this (one hour).
inline constexpr double kMaxDeadlineMs = 3.6e6;
/// noise_eps.
inline constexpr Range kNoiseEpsRange{0.0, 10.0};
/// search_ms: > 0 and at most this (one minute; docs/request.md "The search").
inline constexpr double kMaxSearchMs = 60000.0;

// --- Messages ----------------------------------------------------------------------------

/// Characters of a request's own text (a name, an id, a key) quoted in a message.
inline constexpr std::size_t kMaxQuotedLength = 64;
/// Largest message of a reply or an error (what is longer is cut, ending in "...").
inline constexpr std::size_t kMaxMessageLength = 1024;

/// `text` for a message, in single quotes: at most kMaxQuotedLength characters, then "..."
/// and the full length; bytes outside printable ASCII as \xNN (a message is valid UTF-8
/// whatever the text held). Quote("boat") is "'boat'".
std::string Quote(std::string_view text);
/// The same without the quotes, for a key in a field path: "model_params.<Shown(key)>".
std::string Shown(std::string_view text);
/// `message` cut to kMaxMessageLength characters (the last three "...").
std::string BoundMessage(std::string message);

/// "<field>: is N characters long; give at most <max> characters" when `length` > `max`,
/// else "". The one message of every length limit, wherever it is checked. `field` is
/// written as given (pass a key through Shown()).
std::string LengthError(std::string_view field, std::size_t length, std::size_t max);

}  // namespace tlqr
