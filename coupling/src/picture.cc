#include <coupling/gnuplot.h>
#include <coupling/output_directory.h>
#include <coupling/picture.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <vector>

namespace cohflow::coupling
{
  namespace
  {
    struct Segment
    {
      Eigen::Vector2d from, to;
    };

    // Force class of a contact: 0..n-1 compressive, n..2n-1 tensile, by
    // |f_n| / max |f_n| (rounded up, so that every bearing contact shows).
    unsigned int
    force_class(double f_n, double f_max, unsigned int n)
    {
      const double scaled = std::abs(f_n) / f_max * n;
      const auto   k      = std::min(n - 1, unsigned(std::ceil(scaled)) - 1);
      return f_n < 0 ? n + k : k;
    }

    double
    wrapped(double x, double width)
    {
      return width > 0 ? x - width * std::floor(x / width) : x;
    }

    // The segment, and its image when it crosses the periodic boundary.
    std::vector<Segment>
    segments_of(const dem::Snapshot &s, const dem::ContactRecord &c)
    {
      Eigen::Vector2d a = s.position[c.i];
      a.x()             = wrapped(a.x(), s.cell_width);
      std::vector<Segment> out{{a, a + c.branch}};
      const double         end = a.x() + c.branch.x();
      if (s.cell_width > 0 && (end < 0 || end > s.cell_width))
        {
          const Eigen::Vector2d shift(end < 0 ? s.cell_width : -s.cell_width,
                                      0);
          out.push_back({a + shift, a + c.branch + shift});
        }
      return out;
    }

    void
    write_disks(std::ostream &out, const dem::Snapshot &s, bool walls)
    {
      for (std::size_t k = 0; k < s.n_disks(); ++k)
        if (s.is_wall[k] == walls)
          {
            const double x = wrapped(s.position[k].x(), s.cell_width);
            const double y = s.position[k].y(), r = s.radius[k];
            out << x << ' ' << y << ' ' << r << '\n';
            if (s.cell_width > 0 && x - r < 0)
              out << x + s.cell_width << ' ' << y << ' ' << r << '\n';
            if (s.cell_width > 0 && x + r > s.cell_width)
              out << x - s.cell_width << ' ' << y << ' ' << r << '\n';
          }
      out << "\n\n";
    }

    double
    largest_force(const dem::Snapshot &s)
    {
      double f_max = 0;
      for (const auto &c : s.contacts)
        f_max = std::max(f_max, std::abs(c.f_n));
      return f_max;
    }

    // The classes that have contacts, in data-file order.
    std::vector<unsigned int>
    drawn_classes(const dem::Snapshot &s, const PictureOptions &o)
    {
      const double      f_max = largest_force(s);
      std::vector<bool> used(2 * o.n_classes, false);
      for (const auto &c : s.contacts)
        if (c.f_n != 0)
          used[force_class(c.f_n, f_max, o.n_classes)] = true;
      std::vector<unsigned int> classes;
      for (unsigned int k = 0; k < used.size(); ++k)
        if (used[k])
          classes.push_back(k);
      return classes;
    }

    std::string
    script(const dem::Snapshot  &s,
           const PictureOptions &o,
           const std::string    &data,
           const std::string    &png)
    {
      double y_min = 1e300, y_max = -1e300;
      for (std::size_t k = 0; k < s.n_disks(); ++k)
        {
          y_min = std::min(y_min, s.position[k].y() - s.radius[k]);
          y_max = std::max(y_max, s.position[k].y() + s.radius[k]);
        }
      const double width = s.cell_width > 0 ? s.cell_width : y_max - y_min;
      const auto   plot_height =
        std::max(16u, unsigned(o.width_pixels * (y_max - y_min) / width));
      const unsigned int title_height = o.title.empty() ? 0 : 36;
      const double       total        = plot_height + title_height;
      std::ostringstream g;
      g << "set terminal pngcairo size " << o.width_pixels << ","
        << plot_height + title_height << " background rgb 'white'\n"
        << "if (!exists(\"outfile\")) outfile = '" << png << "'\n"
        << "set output outfile\n"
        << "unset key\nunset border\nunset tics\n"
        << "set lmargin at screen 0\nset rmargin at screen 1\n"
        << "set bmargin at screen 0\nset tmargin at screen "
        << plot_height / total << "\nset size ratio -1\n"
        << "set xrange [0:" << width << "]\n"
        << "set yrange [" << y_min << ":" << y_max << "]\n";
      if (!o.title.empty())
        g << "set label 1 '" << o.title << "' at screen 0.01, screen "
          << 1 - 0.5 * title_height / total << " left front font ',14'\n";
      g << "plot '" << data
        << "' index 0 using 1:2:3 with circles lc rgb '#b0b0b0' lw 0.5, \\\n"
        << "     '" << data
        << "' index 1 using 1:2:3 with circles fs solid 1.0 noborder "
           "lc rgb 'black'";
      const auto classes = drawn_classes(s, o);
      for (std::size_t b = 0; b < classes.size(); ++b)
        {
          const unsigned int k     = classes[b];
          const bool         pull  = k >= o.n_classes;
          const unsigned int level = pull ? k - o.n_classes : k;
          const double lw = o.max_line_width * (level + 1.0) / o.n_classes;
          g << ", \\\n     '" << data << "' index " << b + 2
            << " using 1:2:3:4 with vectors nohead lw " << lw << " lc rgb '"
            << (pull ? "#d62728" : "#1f3a93") << "'";
        }
      g << "\n";
      return g.str();
    }
  } // namespace

  namespace
  {
    std::uint64_t
    pair_key(const dem::ContactRecord &c)
    {
      return (std::uint64_t(c.i) << 32) | std::uint64_t(c.j);
    }
  } // namespace

  void
  ForceNetworkAverage::add(const dem::Snapshot &snapshot)
  {
    for (const auto &c : snapshot.contacts)
      {
        auto &sum = sums[pair_key(c)];
        sum.first += c.f_n;
        sum.second += c.f_t;
      }
    ++count;
  }

  dem::Snapshot
  ForceNetworkAverage::applied_to(const dem::Snapshot &last) const
  {
    dem::Snapshot averaged = last;
    if (count == 0)
      return averaged;
    for (auto &c : averaged.contacts)
      {
        const auto it = sums.find(pair_key(c));
        c.f_n         = it == sums.end() ? 0.0 : it->second.first / count;
        c.f_t         = it == sums.end() ? 0.0 : it->second.second / count;
      }
    return averaged;
  }

  std::string
  force_picture_data(const dem::Snapshot &s, const PictureOptions &o)
  {
    std::ostringstream out;
    out.precision(9);
    write_disks(out, s, false);
    write_disks(out, s, true);
    const double f_max = largest_force(s);
    for (const unsigned int k : drawn_classes(s, o))
      {
        for (const auto &c : s.contacts)
          if (c.f_n != 0 && force_class(c.f_n, f_max, o.n_classes) == k)
            for (const auto &seg : segments_of(s, c))
              out << seg.from.x() << ' ' << seg.from.y() << ' '
                  << seg.to.x() - seg.from.x() << ' '
                  << seg.to.y() - seg.from.y() << '\n';
        out << "\n\n";
      }
    return out.str();
  }

  std::string
  write_force_picture(const std::filesystem::path &png,
                      const dem::Snapshot         &snapshot,
                      const PictureOptions        &options)
  {
    auto data = png, gp = png;
    data.replace_extension(".dat");
    gp.replace_extension(".gp");
    write_text_atomically(data, force_picture_data(snapshot, options));
    write_text_atomically(gp,
                          script(snapshot,
                                 options,
                                 data.filename().string(),
                                 png.filename().string()));
    std::string failure;
    try
      {
        render_png(png, gp, options.gnuplot);
      }
    catch (const std::exception &e)
      {
        failure = e.what();
      }
    return failure;
  }
} // namespace cohflow::coupling
