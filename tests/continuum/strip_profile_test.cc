// The profile that carries a strip's solution to the next strip mesh with
// twice its rows (grid sequencing on a 1D strip, continuum/src
// strip_profile.h): exact on nested strips.
#include <deal.II/base/function.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/lac/vector.h>
#include <deal.II/numerics/vector_tools.h>

#include <gtest/gtest.h>

#include <cmath>

#include "strip_profile.h"

using namespace dealii;

namespace
{
  // Not a polynomial: its Q_k interpolant differs from cell to cell.
  class Wavy : public Function<2>
  {
  public:
    double
    value(const Point<2> &x, const unsigned int) const override
    {
      return std::sin(7 * x[1]) + x[1] * x[1];
    }
  };

  struct Strip
  {
    Strip(unsigned int rows, unsigned int degree)
      : mesh(MPI_COMM_WORLD)
      , fe(degree)
      , dofs(mesh)
    {
      GridGenerator::subdivided_hyper_rectangle(mesh,
                                                {1, rows},
                                                Point<2>(0, 0.2),
                                                Point<2>(0.01, 1.2));
      dofs.distribute_dofs(fe);
      u.reinit(dofs.n_dofs());
    }
    parallel::distributed::Triangulation<2> mesh;
    FE_Q<2>                                 fe;
    DoFHandler<2>                           dofs;
    Vector<double>                          u;
  };
} // namespace

TEST(StripProfile, CarriesTheSolutionExactlyToTheStripWithTwiceTheRows)
{
  for (const unsigned int degree : {1u, 2u, 3u})
    {
      Strip coarse(8, degree), fine(16, degree);
      VectorTools::interpolate(coarse.dofs, Wavy(), coarse.u);
      const cohflow::continuum::StripProfile profile(coarse.dofs,
                                                     coarse.u,
                                                     MPI_COMM_WORLD);
      VectorTools::interpolate(fine.dofs, profile, fine.u);
      // The fine function is the coarse one (nested spaces): equal at any
      // point, to round-off, while either differs from sin by ~h^(k+1).
      double largest_difference = 0, interpolation_error = 0;
      for (unsigned int i = 0; i <= 200; ++i)
        {
          const Point<2> x(0.003, 0.2 + i / 200.0);
          const double   u_coarse =
            VectorTools::point_value(coarse.dofs, coarse.u, x);
          largest_difference =
            std::max(largest_difference,
                     std::abs(VectorTools::point_value(fine.dofs, fine.u, x) -
                              u_coarse));
          interpolation_error =
            std::max(interpolation_error,
                     std::abs(u_coarse - Wavy().value(x, 0)));
        }
      EXPECT_LT(largest_difference, 1e-13) << "Q" << degree;
      EXPECT_GT(interpolation_error, 1e-6) << "Q" << degree;
    }
}
