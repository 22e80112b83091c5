#pragma once

// A sheared shear-cell state for the benchmarks, prepared once (generation,
// compaction, 0.1 strain of shear at tolerance 1e-3) and cached as a
// checkpoint in the working directory; delete the file to rebuild it.

#include <dem/shear_cell.h>

#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>

namespace cohflow::bench
{
  inline dem::ShearCellParameters
  benchmark_cell(unsigned int n_particles, double inertial_number, double eta)
  {
    dem::ShearCellParameters p;
    p.n_particles     = n_particles;
    p.inertial_number = inertial_number;
    p.adhesion_index  = eta;
    p.time_step       = 1e-3;
    p.tolerance       = 1e-3;
    p.max_sweeps      = 500;
    return p;
  }

  /// The cached state of benchmark_cell(...); @p run overrides the NLGS
  /// controls (tolerance, budget, relaxation) of the loaded cell.
  inline std::unique_ptr<dem::ShearCell>
  sheared_cell(const dem::ShearCellParameters &run)
  {
    std::ostringstream name;
    name << "sheared_state_" << run.n_particles << "_I" << run.inertial_number
         << "_eta" << run.adhesion_index << ".bin";
    {
      std::ifstream cached(name.str(), std::ios::binary);
      if (cached)
        try
          {
            auto cell = std::make_unique<dem::ShearCell>(run);
            cell->load_state(cached);
            return cell;
          }
        catch (const std::runtime_error &e)
          {
            std::cerr << name.str() << ": " << e.what() << "; rebuilding\n";
          }
    }
    std::cerr << "preparing " << name.str() << '\n';
    dem::ShearCell cell(
      benchmark_cell(run.n_particles, run.inertial_number, run.adhesion_index));
    cell.prepare();
    cell.run_until(0.1);
    {
      std::ofstream out(name.str(), std::ios::binary);
      cell.save_state(out);
    }
    return sheared_cell(run);
  }
} // namespace cohflow::bench
