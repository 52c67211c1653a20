// The cost of contracting a dual edge (Garland, Willmott & Heckbert 2001, eq. 15):
//   E = Efit + α1·Edir + α2·Eshape
// Efit: mean squared distance of the merged surface to its best plane, in model units² (so the
//   cost does not depend on the model's size, see model_frame.h);
// Edir: area-weighted mean of (1 − nᵀn_i)², penalising folds and flipped faces;
// irregularity γ = ρ²/(4π·w) (a flat disc has γ = 1, an equilateral triangle 1.65).
//
// The paper's shape penalty is Eshape = 1 − max(γ1, γ2)/γ and its terms are per-cluster means.
// Taken literally that degenerates: a large compact cluster absorbing an irregular small
// neighbour scores Eshape ≈ −0.5 whatever its size, while the mean Efit of a cluster in model
// units stays ~1e-3 or less, so one cluster grows over the whole surface (paraboloid of 1920
// triangles: at K = 64 one cluster holds 870 faces and the RMS plane distance is 0.17 of the
// 2-unit model; 20480-triangle sphere at K = 1000: one cluster of 4025 faces, median 2). The
// default cost therefore weights the whole sum by the merged cluster's share of the model's
// area and measures shape as the merged cluster's excess irregularity γ − 1:
//   E = (w/W)·(Efit + α1·Edir + α2·(γ − 1))
// i.e. integrals rather than means, so small clusters merge before large ones grow (balanced
// trees), compact results are preferred, and folds (Edir) and curvature (Efit) still count in
// proportion. Both are scale-free (model units, area fractions). ClusterOptions::Cost::kPaper
// keeps the literal version for comparison.
#pragma once
#include "cluster/cluster_options.h"
#include "cluster/plane_fit.h"

namespace facerad {

// ρ²/(4πw); 0 for a cluster without area (a degenerate face has no shape to protect).
inline double irregularity(double perimeter, double area) {
  return area > 0.0 ? perimeter * perimeter / (4.0 * kPiD * area) : 0.0;
}

struct MergeCost {
  double fit = 0, dir = 0, shape = 0, total = 0;
};

inline double paper_shape_error(double gamma_merged, double gamma_a, double gamma_b) {
  return gamma_merged > 0.0 ? 1.0 - std::max(gamma_a, gamma_b) / gamma_merged : 0.0;
}

// merged: the summed quadrics; merged_perimeter: ρa + ρb − 2·shared; gamma_a/b: the parts'
// irregularities; inverse_model_area: 1/W in model units (for the area-weighted cost).
inline MergeCost merge_cost(const ClusterQuadric& merged, double merged_perimeter, double gamma_a, double gamma_b,
                            double inverse_model_area, const ClusterOptions& options, PlaneFit& fit) {
  MergeCost cost;
  fit = fit_plane(merged, false);
  cost.fit = fit_error(merged, fit);
  cost.dir = options.dir_bias != 0.0 ? direction_error(merged, fit.normal) : 0.0;
  const double gamma = irregularity(merged_perimeter, merged.area);
  if (options.cost == ClusterOptions::Cost::kPaper) {
    cost.shape = options.shape_bias != 0.0 ? paper_shape_error(gamma, gamma_a, gamma_b) : 0.0;
    cost.total = cost.fit + options.dir_bias * cost.dir + options.shape_bias * cost.shape;
  } else {
    cost.shape = gamma > 0.0 ? gamma - 1.0 : 0.0;
    double area_fraction = merged.area * inverse_model_area;
    cost.total = area_fraction * (cost.fit + options.dir_bias * cost.dir + options.shape_bias * cost.shape);
  }
  return cost;
}

// A lower bound of merge_cost(...).total that needs no eigen-solve, for deferring evaluations
// (face_clustering.cpp): the contraction queues an edge under this bound and computes the real
// cost only when the bound reaches the top of the heap. Valid when dir_bias >= 0:
// - Efit·w = λ_min(Z) of the merged cluster, and Z_merged = Z_a + Z_b + (between-part scatter,
//   positive semi-definite), so by Weyl's inequality λ_min(Z_merged) >= λ_min(Z_a) + λ_min(Z_b).
//   fit_floor_sum is that sum (each part's λ_min as the contraction computed it); it is shrunk by
//   1e-6 relative and 1e-10 absolute (model units², far above the ~1e-15 round-off of computing
//   λ_min from the quadric sums, and above the float storage of the floors) so the bound stays
//   below the COMPUTED Efit, not just the exact one;
// - Edir >= 0, dropped;
// - the shape term is computed by the same expression as merge_cost, so it is equal bit for bit.
// Rounding is monotone, so the bound evaluated with the same operation order as merge_cost is
// <= the computed total.
inline double merge_cost_lower_bound(double merged_area, double fit_floor_sum, double merged_perimeter,
                                     double gamma_a, double gamma_b, double inverse_model_area,
                                     const ClusterOptions& options) {
  double fit = 0.0;
  if (merged_area > 0.0) fit = std::max(0.0, fit_floor_sum * (1.0 - 1e-6) / merged_area - 1e-10);
  const double gamma = irregularity(merged_perimeter, merged_area);
  if (options.cost == ClusterOptions::Cost::kPaper) {
    double shape = options.shape_bias != 0.0 ? paper_shape_error(gamma, gamma_a, gamma_b) : 0.0;
    return fit + options.shape_bias * shape;
  }
  double shape = gamma > 0.0 ? gamma - 1.0 : 0.0;
  double area_fraction = merged_area * inverse_model_area;
  return area_fraction * (fit + options.shape_bias * shape);
}

}  // namespace facerad
