#pragma once
// A scene file (TOML) parsed and validated into plain values. The format is documented in
// ARCHITECTURE.md ("Scene format"); every key is checked here and unknown keys are errors.
//
// Units: the scene chooses its own consistent units (lengths in the unit of `diameter`, ...).
// k_star = k / (rho_p d^3 gamma_dot^2) is the rigidity used by the shear experiments.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace bagnold {

struct SpeciesSpec {
  std::int64_t count = 0;
  double diameter = 1.0;
  double density = 1.0;
};

/// One particle given explicitly ([[particles.list]]), for collision and wall scenes.
struct ParticleSpec {
  std::array<double, 3> position{};
  std::array<double, 3> velocity{};
  std::array<double, 3> angular_velocity{};
  double diameter = 1.0;
  double density = 1.0;
  bool fixed = false;
};

/// A [[wall]] entry. Its material keys are optional; each one not given takes the particles'
/// [contact] value (laws_from_scene.cpp builds the wall's laws from them).
/// [particles.base]: a rough base of fixed spheres, a random monolayer (init/random_placement.hpp).
struct BaseSpec {
  std::int64_t count = 0;
  double diameter = 1.0;
  double density = 1.0;
  double y = 0.0;  ///< height of the centres (default: resting on the box's bottom, lo_y + d/2)
};

/// [[particles.fill]]: free spheres placed at random, clear of each other and of everything
/// before them, with centres in [y_from, y_to]; at rest.
struct FillSpec {
  std::int64_t count = 0;
  double diameter = 1.0;
  double density = 1.0;
  double y_from = 0.0, y_to = 0.0;
};

struct WallSpec {
  std::string shape = "plane";                  ///< plane | cylinder (axis along z)
  std::array<double, 3> point{};                ///< plane: a point of it
  std::array<double, 3> normal{0.0, 1.0, 0.0};  ///< plane: unit inward normal (normalised by the parser)
  std::array<double, 3> centre{};               ///< cylinder: a point of its axis
  double radius = 0.0;                          ///< cylinder
  double spin = 0.0;                            ///< cylinder: angular velocity about +z
  std::array<double, 3> velocity{};
  std::optional<double> restitution;     ///< e of a sphere-wall contact
  std::optional<double> friction;        ///< mu of a sphere-wall contact (tangential laws)
  std::optional<double> stiffness;       ///< k (linear) or K1 (walton_braun) of a sphere-wall contact
  std::optional<double> youngs_modulus;  ///< hertz: the wall's own E
  std::optional<double> poisson_ratio;   ///< hertz: the wall's own nu
  bool rigid = false;                    ///< hertz: E = infinity (the sphere alone deforms)
};

struct ContactSpec {
  std::string normal = "linear";       ///< linear | walton_braun | hertz
  double restitution = 1.0;            ///< e (linear, walton_braun at low speed, hertz)
  double stiffness = 0.0;              ///< k (linear) or K1 (walton_braun), force/length
  bool limit_damping = false;          ///< linear/hertz: clamp fn >= 0
  double wb_reference_speed = 0.0;     ///< walton_braun: impact speed at which e = restitution
                                       ///< (units of d gamma_dot if sheared); 0: constant e
  double youngs_modulus = 0.0;         ///< hertz
  double poisson_ratio = 0.3;          ///< hertz
  std::string tangential = "none";     ///< none | spring | mindlin_deresiewicz (hertz only)
  double friction = 0.0;               ///< mu
  double tangential_stiffness_ratio = 2.0 / 7.0;  ///< kt / kn (spring with linear-type laws)
};

/// [measure.profile]: coarse-grained depth profiles along y (measure/depth_profile.hpp), lengths
/// in units of the reference diameter d.
struct ProfileSpec {
  bool enabled = false;
  double width = 0.2;     ///< Gaussian kernel width w (Weinhart et al. 2012 use 0.2 d)
  double cutoff = 1.0;    ///< kernel cutoff (default 5 w)
  double spacing = 0.05;  ///< grid spacing (default w / 4)
  std::int64_t batches = 20;  ///< batch means for the per-bin standard errors
};

struct SceneConfig {
  std::string name;
  int dimension = 3;
  std::uint64_t seed = 1;

  std::vector<SpeciesSpec> species;       ///< generated packings (count/diameter/density)
  std::vector<ParticleSpec> particle_list; ///< explicit particles (boundary = "explicit")
  std::optional<BaseSpec> base;            ///< explicit scenes: a generated base of fixed spheres
  std::vector<FillSpec> fills;             ///< explicit scenes: generated free spheres
  double solids_fraction = 0.0;
  double velocity_fluctuation = 0.5;  ///< rms, units of shear_rate * diameter (or absolute if no shear)
  /// Slot (and id) order of the generated particles: "packing" (the packer's), "layers" (by
  /// y layer, then z, then x; threads work on slot blocks, so blocks become y slabs), or "auto":
  /// layers when the run has more than one thread, packing on one (initial_state.cpp says why).
  std::string order = "auto";

  std::string boundary = "lees_edwards";  ///< lees_edwards | periodic | explicit
  std::array<double, 3> aspect{1.0, 1.0, 1.0};
  double shear_rate = 0.0;
  // boundary = "explicit": the box is given, with per-dimension periodicity, walls and gravity
  std::array<double, 3> box_lo{};
  std::array<double, 3> box_length{};
  std::array<bool, 3> periodic{false, false, false};
  std::vector<WallSpec> walls;
  std::array<double, 3> gravity{};

  ContactSpec contact;

  double strain = 0.0;                 ///< run length as gamma_dot t (sheared scenes)
  double time = 0.0;                   ///< run length as time (unsheared scenes)
  double steps_per_collision = 50.0;   ///< dt = t_c / this
  std::optional<double> dt;            ///< explicit time step (refused above t_c / 5)
  bool allow_unsafe_dt = false;        ///< stability studies only: accept dt up to t_c
  double skin = 0.1;                   ///< units of the reference diameter
  double max_overlap = 0.1;            ///< hard limit on overlap / (r_i + r_j): run stops beyond
  double warn_overlap = 0.02;          ///< reported when exceeded
  std::int64_t check_every = 20;       ///< steps between health checks (run/health_check.hpp)

  std::int64_t sample_every = 20;
  double transient = 0.0;              ///< in strain (sheared) or time units: discarded samples
  ProfileSpec profile;
  std::int64_t checkpoint_every = 0;   ///< steps between checkpoints (0: none)

  std::string resolved_toml;           ///< the scene as run, after --set overrides

  bool sheared() const { return boundary == "lees_edwards"; }
  bool explicit_particles() const { return boundary == "explicit"; }
  std::int64_t total_count() const;
  /// Number-mean diameter: the length unit of the non-dimensional results.
  double reference_diameter() const;
  /// Material density (all generated species share it; explicit scenes: the first particle's).
  double reference_density() const;
  /// Distinct (diameter, density) pairs of the scene's particles, for the stiffest-pair t_c.
  std::vector<std::array<double, 2>> particle_kinds() const;
};

/// Parse a scene. `overrides` are "dotted.key=value" strings (value in TOML syntax; a bare word
/// is taken as a string), applied before validation. Throws SceneError.
SceneConfig parse_scene(const std::string& toml_text, const std::vector<std::string>& overrides = {});
SceneConfig load_scene(const std::string& path, const std::vector<std::string>& overrides = {});

}  // namespace bagnold
