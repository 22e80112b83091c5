#pragma once

// Small, fast flow problems shared by the continuum tests: every run is a
// strip of a few hundred cells, quiet, and writes no files.

#include <continuum/flow_solver.h>
#include <coupling/rheology_registry.h>

#include <cmath>
#include <memory>
#include <string>

namespace cohflow::testing
{
  constexpr double pi = 3.14159265358979323846;

  struct FlowCase
  {
    continuum::FlowProblem       problem;
    std::string                  model = "mu(I)";
    coupling::RheologyParameters rheology;

    FlowCase()
    {
      problem.discretization.coarse_cells       = 4;
      problem.discretization.global_refinements = 3;
    }

    double
    rho_b() const
    {
      return problem.geometry.packing_fraction * rheology.grains.density;
    }

    double
    theta() const
    {
      return problem.geometry.angle * pi / 180;
    }

    std::unique_ptr<coupling::Rheology>
    law() const
    {
      return coupling::create_rheology(model, rheology);
    }

    continuum::FlowSummary
    run() const
    {
      const auto                l = law();
      continuum::FlowSolver     solver(problem, *l);
      continuum::OutputSettings output;
      output.quiet       = true;
      output.write_files = false;
      return solver.run(output);
    }
  };

  inline FlowCase
  bagnold_case(unsigned int refinements = 3)
  {
    FlowCase c;
    c.problem.discretization.global_refinements = refinements;
    return c;
  }

  inline FlowCase
  constant_cohesion_case(double cohesion, double depth = 0.04)
  {
    FlowCase c;
    c.model                          = "constant cohesion";
    c.rheology.coefficients.cohesion = cohesion;
    c.problem.geometry.depth         = depth;
    return c;
  }

  /// The shipped channel scene's cross-section: 80 mm x 40 mm at 27
  /// degrees, mu(I), no adaptive cycles.
  inline FlowCase
  channel_case()
  {
    FlowCase c;
    c.problem.geometry.scene                 = "inclined channel";
    c.problem.geometry.depth                 = 0.04;
    c.problem.geometry.half_width            = 0.04;
    c.problem.geometry.angle                 = 27;
    c.problem.discretization.adaptive_cycles = 0;
    return c;
  }

  inline FlowCase
  chute_case()
  {
    FlowCase c;
    c.problem.geometry.scene              = "vertical chute";
    c.problem.geometry.half_width         = 0.02;
    c.problem.geometry.confining_pressure = 500;
    return c;
  }

  inline FlowCase
  cohesive_plane_case(double adhesion_force = 1.0)
  {
    FlowCase c;
    c.model                               = "cohesive mu(I)";
    c.rheology.grains.adhesion_force      = adhesion_force;
    c.problem.discretization.coarse_cells = 8;
    return c;
  }
} // namespace cohflow::testing
