#include <dem/neighbour_list.h>

#include <algorithm>
#include <cmath>

namespace cohflow::dem
{
  namespace
  {
    bool
    qualifies(const PairSearchInput &in,
              const std::uint32_t    i,
              const std::uint32_t    j)
    {
      if (in.body[i] == in.body[j])
        return false;
      if (!in.body_is_mobile[in.body[i]] && !in.body_is_mobile[in.body[j]])
        return false;
      const double dx    = minimum_image(in.x[j] - in.x[i], in.periodic_width);
      const double dy    = in.y[j] - in.y[i];
      const double reach = in.radius[i] + in.radius[j] + in.margin;
      return dx * dx + dy * dy < reach * reach;
    }

    /// A uniform grid over the disks' bounding box, x wrapped if periodic.
    struct CellGrid
    {
      double       x0 = 0, y0 = 0, cell_x = 1, cell_y = 1;
      unsigned int nx = 1, ny = 1;
      bool         periodic = false;

      unsigned int
      column(double x) const
      {
        const auto c = static_cast<long>(std::floor((x - x0) / cell_x));
        return static_cast<unsigned int>(std::clamp<long>(c, 0, nx - 1));
      }

      unsigned int
      row(double y) const
      {
        const auto r = static_cast<long>(std::floor((y - y0) / cell_y));
        return static_cast<unsigned int>(std::clamp<long>(r, 0, ny - 1));
      }

      /// Distinct neighbouring columns of @p c (wrapped when periodic).
      std::vector<unsigned int>
      neighbour_columns(unsigned int c) const
      {
        std::vector<unsigned int> columns;
        for (int dc = -1; dc <= 1; ++dc)
          {
            long n = static_cast<long>(c) + dc;
            if (periodic)
              n = (n + nx) % nx;
            else if (n < 0 || n >= static_cast<long>(nx))
              continue;
            const auto u = static_cast<unsigned int>(n);
            if (std::find(columns.begin(), columns.end(), u) == columns.end())
              columns.push_back(u);
          }
        return columns;
      }
    };

    CellGrid
    make_grid(const PairSearchInput &in)
    {
      const double r_max =
        *std::max_element(in.radius.begin(), in.radius.end());
      const double side       = 2 * r_max + in.margin;
      const auto [y_lo, y_hi] = std::minmax_element(in.y.begin(), in.y.end());
      CellGrid grid;
      grid.periodic = in.periodic_width > 0;
      grid.y0       = *y_lo;
      grid.ny = std::max(1u, static_cast<unsigned int>((*y_hi - *y_lo) / side));
      grid.cell_y = std::max(side, (*y_hi - *y_lo) / grid.ny);
      if (grid.periodic)
        {
          grid.x0 = 0;
          grid.nx =
            std::max(1u, static_cast<unsigned int>(in.periodic_width / side));
          grid.cell_x = in.periodic_width / grid.nx;
        }
      else
        {
          const auto [x_lo, x_hi] =
            std::minmax_element(in.x.begin(), in.x.end());
          grid.x0 = *x_lo;
          grid.nx =
            std::max(1u, static_cast<unsigned int>((*x_hi - *x_lo) / side));
          grid.cell_x = std::max(side, (*x_hi - *x_lo) / grid.nx);
        }
      return grid;
    }
  } // namespace

  std::vector<DiskPair>
  find_pairs_with_cell_list(const PairSearchInput &in,
                            std::size_t           *n_distance_checks)
  {
    std::size_t       checks = 0;
    const std::size_t n      = in.radius.size();
    if (n < 2)
      return {};
    const CellGrid    grid    = make_grid(in);
    const std::size_t n_cells = std::size_t(grid.nx) * grid.ny;

    // Counting sort of the disks by cell.
    std::vector<std::uint32_t> cell_of(n), start(n_cells + 1, 0), sorted(n);
    for (std::size_t d = 0; d < n; ++d)
      {
        cell_of[d] = grid.row(in.y[d]) * grid.nx + grid.column(in.x[d]);
        ++start[cell_of[d] + 1];
      }
    for (std::size_t c = 0; c < n_cells; ++c)
      start[c + 1] += start[c];
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t d = 0; d < n; ++d)
      sorted[fill[cell_of[d]]++] = static_cast<std::uint32_t>(d);

    std::vector<std::vector<unsigned int>> columns(grid.nx);
    for (unsigned int c = 0; c < grid.nx; ++c)
      columns[c] = grid.neighbour_columns(c);

    std::vector<DiskPair>      pairs;
    std::vector<std::uint32_t> partners;
    for (std::uint32_t i = 0; i < n; ++i)
      {
        partners.clear();
        const unsigned int row = cell_of[i] / grid.nx;
        const unsigned int col = cell_of[i] % grid.nx;
        for (long r = long(row) - 1; r <= long(row) + 1; ++r)
          {
            if (r < 0 || r >= long(grid.ny))
              continue;
            for (const unsigned int c : columns[col])
              {
                const std::size_t cell = std::size_t(r) * grid.nx + c;
                for (std::uint32_t k = start[cell]; k < start[cell + 1]; ++k)
                  if (sorted[k] > i)
                    {
                      ++checks;
                      if (qualifies(in, i, sorted[k]))
                        partners.push_back(sorted[k]);
                    }
              }
          }
        std::sort(partners.begin(), partners.end());
        for (const auto j : partners)
          pairs.push_back({i, j});
      }
    if (n_distance_checks)
      *n_distance_checks = checks;
    return pairs;
  }

  std::vector<DiskPair>
  find_pairs_brute_force(const PairSearchInput &in)
  {
    std::vector<DiskPair> pairs;
    const auto            n = static_cast<std::uint32_t>(in.radius.size());
    for (std::uint32_t i = 0; i < n; ++i)
      for (std::uint32_t j = i + 1; j < n; ++j)
        if (qualifies(in, i, j))
          pairs.push_back({i, j});
    return pairs;
  }
} // namespace cohflow::dem
