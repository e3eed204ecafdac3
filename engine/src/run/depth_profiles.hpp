#pragma once
// The depth profiles a scene asked for ([measure.profile]): every steady sample's particles and
// contacts coarse-grained along y (measure/depth_profile.hpp), time-averaged, with per-bin
// standard errors from batch means, written to /profiles/<name> in the layout the pipeline reads
// (experiments/README.md, "Profiles in the run output").
//
// Free particles make the fields; fixed particles (a bumpy base) act as boundaries, like walls:
// their contacts with free ones are spread from the free centre to the contact point. The time
// average is that of the sums (so u = <j> / <rho> and the kinetic stress is taken about that
// mean flow, Goldhirsch 2010): each field is computed from the summed snapshots of all steady
// samples, and its standard error from the same field of `batches` consecutive batches of them,
// stderr = sd(batch values) / sqrt(B) with B - 1 dof, which assumes batches longer than the
// correlation time (not yet calibrated against seed ensembles; the Weinhart et al. 2012
// reference profiles carry no error at all).
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "bagnold/box.hpp"
#include "bagnold/contact_tally.hpp"
#include "bagnold/io/h5_file.hpp"
#include "bagnold/measure/depth_profile.hpp"
#include "bagnold/particles.hpp"
#include "bagnold/scene/scene.hpp"

namespace bagnold {

class DepthProfiles {
 public:
  /// `steady_samples`: how many samples the run will give after its transient (RunPlan).
  DepthProfiles(const SceneConfig& scene, const Box<3>& box, std::int64_t steady_samples);

  /// One steady sample: the state and the contacts its measuring step kept.
  void add(const Particles<3>& p, const ContactTally<3>& tally, double time);

  std::int64_t samples() const { return samples_; }
  void write(H5File& h5) const;
  nlohmann::json summary() const;

 private:
  struct Field {
    std::string name, units;
    std::vector<double> value, error;  ///< error: the standard error
  };
  std::vector<Field> fields() const;

  DepthGrid grid_;
  GaussianKernel1D kernel_;
  double area_;
  std::int64_t expected_, samples_ = 0;
  std::vector<DepthProfileAccumulator> batches_;
  std::vector<std::int64_t> batch_samples_;
  double first_ = 0.0, last_ = 0.0;
};

}  // namespace bagnold
