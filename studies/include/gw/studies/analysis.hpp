#pragma once
// The analysis of a study's members (gw/studies/plan.hpp): their outputs read back, the
// deviations, totals, fits and onsets of the reports (gw/studies/report.hpp).
#include <string>
#include <vector>

#include "gw/fields/field_set.hpp"
#include "gw/studies/plan.hpp"
#include "gw/studies/report.hpp"

namespace gw::studies {

/// ||a - b||_2 / ||b||_2 over the cells where mask is true (NaN cells excluded).
double relative_l2(const std::vector<double>& a, const std::vector<double>& b, const std::vector<bool>& mask);

/// A profile on a grid with its standard errors (errors empty: exact, as the continuum's).
struct Profile {
  std::vector<double> value, error;
};

/// relative_l2(a.value, b.value, mask) with its error propagated to first order from the errors
/// of both profiles, cells independent: a lower bound where neighbouring cells fluctuate together
/// (seed_deviation measures it over runs instead). Near the noise floor (a and b equal within
/// their errors) the deviation is biased upward and the linear error is only a rough guide.
Deviation relative_deviation(const Profile& a, const Profile& b, const std::vector<bool>& mask);

/// The deviation of system a from system b, each given by its independent runs' profiles (b may
/// be one exact profile, without errors, as the continuum): relative_l2 of the runs' means. Its
/// error takes each side with two or more runs from the jackknife over those runs (the mean
/// without run k; this keeps the cells' correlations, which the first-order propagation treats
/// as independent and so underestimates), and a side with one run from the propagation of its
/// errors; the two sides add in quadrature.
Deviation seed_deviation(const std::vector<Profile>& a, const std::vector<Profile>& b, const std::vector<bool>& mask);

/// Profiles of several sizes extrapolated to d -> 0 cell by cell: in every cell a weighted straight
/// line in d through the systems' values (weights 1 / error^2), its intercept and the intercept's
/// error. Both leading finite-size corrections of a column at a fixed hydrodynamic state are
/// linear in d: the excluded volume at the wall and the 1 / N ~ d of the fluctuations. A cell
/// without a positive, finite error in every system is NaN. chi2 and dof sum the cells' fits over
/// `mask` (dof = 0 for two sizes).
struct Extrapolated {
  Profile profile;
  double chi2 = 0.0;
  std::size_t dof = 0;
};
Extrapolated extrapolate_to_zero(const std::vector<double>& d, const std::vector<Profile>& systems,
                                 const std::vector<bool>& mask);

/// The deviation from b of the d -> 0 profile of systems given by their independent runs
/// (runs[g]: the runs of size d[g]). Its error is the jackknife over the seed index when every
/// system has the same number (>= 2) of runs: run k of every size is left out together, with the
/// cells' weights of the whole set, so the cells' correlations are kept. Otherwise the first-order
/// propagation of the extrapolated profile's errors (a lower bound, as in relative_deviation).
Deviation extrapolated_deviation(const std::vector<double>& d, const std::vector<std::vector<Profile>>& runs,
                                 const Profile& b, const std::vector<bool>& mask);

/// The mean of independent runs' profiles, cell by cell, with the seed-to-seed standard error
/// (two or more runs) or the single run's own error. A cell that is not finite in some run is NaN.
Profile seed_mean(const std::vector<Profile>& runs);

/// Cells of the bed: centre at or above wall_layer and reference packing >= min_packing.
std::vector<bool> bed_mask(const fields::Grid& grid, const std::vector<double>& reference_packing,
                           double wall_layer, double min_packing);

/// Thesis Fig. 5.3 quantities of one profile (case units): total dissipation I_d = integral of
/// the dissipation density over z (per unit base), and total temperature per mass k_B T_t / m =
/// integral n T dz / (m integral n dz), the mean kinetic temperature per particle.
double total_dissipation(const fields::FieldSet& fs);
double total_temperature_per_mass(const fields::FieldSet& fs, double mass);

/// Reads every member's particle field file (checks the common grid), averages the seeds of each
/// system, solves the continuum once per closure of the reference, computes the report (the
/// members' deviations against the first closure; every closure's gap at each d and at d -> 0)
/// and writes report.json, report.md, profiles.{png,svg} and totals.{png,svg} (if gnuplot is
/// there) into the study directory.
StudyReport analyse(const Plan& plan);

/// Reads every vibrated member (member.json, fields.h5), averages the seeds of each system,
/// computes a0, w0 (with the power-law fits
/// over d when there are >= 2 sizes), C for x-z members and S* per d (>= 2 strengths), and writes
/// report.json, report.md and the plots: lfo.{png,svg} (a0 and w0 vs d), profiles.{png,svg}
/// (z members), convection.{png,svg} (C vs S per d, S* vs d).
VibratedReport analyse_vibrated(const Plan& plan);

/// analyse_vibrated for a vibrated plan, else analyse; returns the report in Markdown.
std::string analyse_to_markdown(const Plan& plan);

}  // namespace gw::studies
