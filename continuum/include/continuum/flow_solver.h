#pragma once

// Fully developed granular flows with a pressure-dependent rheology: a
// scalar nonlinear elliptic problem for the streamwise velocity u,
//   -div(eta_eff(|grad u|, p) grad u) = f,
// on the domain of a scene (flow_scene.h: inclined plane, vertical chute,
// inclined channel), solved with deal.II (Q_k elements, p4est mesh,
// Trilinos AMG) in flow_solver.cc and nonlinear_solver.cc. This header
// carries no deal.II: including it costs nothing.

#include <continuum/flow_problem.h>
#include <continuum/flow_summary.h>
#include <coupling/rheology.h>

#include <mpi.h>

#include <memory>
#include <string>

namespace cohflow::continuum
{
  /// The solver (deal.II tutorial shape inside: setup_system,
  /// assemble_system, solve, output_results, refine_mesh, process_solution).
  /// The law is built by the caller, once, and outlives the solver.
  class FlowSolver
  {
  public:
    /// Builds the scene problem.geometry.scene names (create_scene()).
    FlowSolver(const FlowProblem        &problem,
               const coupling::Rheology &law,
               MPI_Comm                  communicator = MPI_COMM_WORLD);
    ~FlowSolver();

    /// Solves, and writes the output files (profile, summary, coverage,
    /// ParaView) unless told not to.
    FlowSummary
    run(const OutputSettings &output);

    /// After run(): assembles the Newton tangent and the residual at the
    /// solution once more (every cell's quadrature, the law at each point,
    /// the global matrix) and returns the number of cells this rank
    /// assembled. The continuum's kernel, timed by bench/flow_assembly.cc.
    std::size_t
    assemble_tangent_at_solution();

  private:
    class Implementation;
    std::unique_ptr<Implementation> impl;
  };
} // namespace cohflow::continuum
