#pragma once

// A strip's solution as the function of s it stands for (deal.II; included
// by flow_solver.cc only): what carries a 1D profile from one strip mesh to
// the next one with twice its rows (grid sequencing on a strip regenerates
// the mesh instead of refining it, FlowDomain::refine_rows_only).

#include <deal.II/base/function.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_values.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace cohflow::continuum
{
  /// u(s) on the strip's x = 0 side, cell by cell: the restriction of a Q_k
  /// solution to that side is a polynomial of degree k in s, kept as its
  /// values at k + 1 equidistant points of each cell and evaluated by
  /// Lagrange interpolation, so that interpolating it onto a nested finer
  /// strip is exact. Gathered from every rank; value() at any s of the
  /// strip on any rank.
  class StripProfile : public dealii::Function<2>
  {
  public:
    template <typename Vector>
    StripProfile(const dealii::DoFHandler<2> &dof_handler,
                 const Vector                &solution,
                 const MPI_Comm               comm)
      : degree(dof_handler.get_fe().degree)
    {
      std::vector<dealii::Point<2>> points;
      for (unsigned int j = 0; j <= degree; ++j)
        points.emplace_back(0, double(j) / degree);
      const dealii::Quadrature<2> side(points,
                                       std::vector<double>(points.size(), 1));
      dealii::FEValues<2>         fe_values(dof_handler.get_fe(),
                                    side,
                                    dealii::update_values |
                                      dealii::update_quadrature_points);
      std::vector<double>         u(points.size()), local;
      for (const auto &cell : dof_handler.active_cell_iterators())
        if (cell->is_locally_owned() && cell->face(0)->center()[0] == 0)
          {
            fe_values.reinit(cell);
            fe_values.get_function_values(solution, u);
            local.push_back(fe_values.quadrature_point(0)[1]);
            local.push_back(fe_values.quadrature_point(degree)[1]);
            local.insert(local.end(), u.begin(), u.end());
          }
      const std::size_t stride = degree + 3;
      for (const auto &part : dealii::Utilities::MPI::all_gather(comm, local))
        for (std::size_t i = 0; i + stride <= part.size(); i += stride)
          cells.push_back({part[i],
                           part[i + 1],
                           {part.begin() + i + 2, part.begin() + i + stride}});
      std::sort(cells.begin(), cells.end(), [](const auto &a, const auto &b) {
        return a.s_min < b.s_min;
      });
    }

    double
    value(const dealii::Point<2> &x, const unsigned int = 0) const override
    {
      const double s = x[1];
      auto         it =
        std::upper_bound(cells.begin(),
                         cells.end(),
                         s,
                         [](double v, const Cell &c) { return v < c.s_min; });
      const Cell  &c = *(it == cells.begin() ? it : std::prev(it));
      const double t = (s - c.s_min) / (c.s_max - c.s_min) * degree;
      double       u = 0;
      for (unsigned int j = 0; j <= degree; ++j)
        {
          double weight = 1;
          for (unsigned int m = 0; m <= degree; ++m)
            if (m != j)
              weight *= (t - m) / (double(j) - m);
          u += weight * c.values[j];
        }
      return u;
    }

  private:
    struct Cell
    {
      double              s_min, s_max;
      std::vector<double> values; ///< at s_min + j (s_max - s_min) / degree
    };
    unsigned int      degree;
    std::vector<Cell> cells;
  };
} // namespace cohflow::continuum
