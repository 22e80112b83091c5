#include <coupling/hdf5.h>
#include <coupling/json.h>
#include <coupling/material.h>
#include <dem/adhesion_rule.h>
#include <dem/gravity_flow.h>
#include <dem/shear_cell.h>
#include <dem/size_distribution.h>

#include <sstream>

namespace cohflow::coupling
{
  namespace
  {
    std::string
    text(double x)
    {
      std::ostringstream out;
      out.precision(12);
      out << x;
      return out.str();
    }

    void
    compare(std::vector<std::string> &out,
            const std::string        &field,
            const std::string        &a,
            const std::string        &b,
            const std::string        &a_name,
            const std::string        &b_name)
    {
      if (a != b)
        out.push_back(field + " " + a + " (" + a_name + ") against " + b +
                      " (" + b_name + ")");
    }
  } // namespace


  bool
  GrainMaterial::operator==(const GrainMaterial &o) const
  {
    return size_ratio == o.size_ratio &&
           size_distribution == o.size_distribution && friction == o.friction &&
           adhesion_rule == o.adhesion_rule &&
           break_distance == o.break_distance;
  }


  namespace
  {
    template <typename Cell>
    GrainMaterial
    material_of_cell(const Cell &cell)
    {
      GrainMaterial m;
      m.size_ratio        = cell.size_ratio;
      m.size_distribution = dem::name_of(cell.size_law);
      m.friction          = cell.friction;
      m.adhesion_rule     = dem::name_of(cell.adhesion_rule);
      m.break_distance    = cell.adhesion_gap_tolerance;
      return m;
    }
  } // namespace

  GrainMaterial
  material_of(const dem::ShearCellParameters &cell)
  {
    return material_of_cell(cell);
  }

  GrainMaterial
  material_of(const dem::GravityFlowParameters &cell)
  {
    return material_of_cell(cell);
  }


  std::string
  describe(const GrainMaterial &m)
  {
    return "size ratio " + text(m.size_ratio) + " (" + m.size_distribution +
           "), mu_s " + text(m.friction) + ", adhesion rule '" +
           m.adhesion_rule + "', break distance " + text(m.break_distance) +
           " d";
  }


  std::vector<std::string>
  differences(const GrainMaterial &a,
              const GrainMaterial &b,
              const std::string   &a_name,
              const std::string   &b_name)
  {
    std::vector<std::string> out;
    const auto               field =
      [&](const std::string &name, const std::string &x, const std::string &y) {
        compare(out, name, x, y, a_name, b_name);
      };
    field("size ratio", text(a.size_ratio), text(b.size_ratio));
    field("size distribution", a.size_distribution, b.size_distribution);
    field("friction mu_s", text(a.friction), text(b.friction));
    field("adhesion rule",
          "'" + a.adhesion_rule + "'",
          "'" + b.adhesion_rule + "'");
    field("break distance",
          text(a.break_distance) + " d",
          text(b.break_distance) + " d");
    return out;
  }


  void
  require_same_material(const GrainMaterial &a,
                        const std::string   &a_name,
                        const GrainMaterial &b,
                        const std::string   &b_name,
                        const std::string   &what)
  {
    const auto d = differences(a, b, a_name, b_name);
    if (d.empty())
      return;
    std::string message = "cannot " + what + ": the materials differ (";
    for (std::size_t k = 0; k < d.size(); ++k)
      message += (k ? "; " : "") + d[k];
    throw MaterialMismatch(message + ")");
  }

  void
  write_material(const hdf5::Group &g, const GrainMaterial &m)
  {
    g.set_attribute("size_ratio", m.size_ratio);
    g.set_attribute("size_distribution", m.size_distribution);
    g.set_attribute("friction", m.friction);
    g.set_attribute("adhesion_rule", m.adhesion_rule);
    g.set_attribute("break_distance", m.break_distance);
  }

  GrainMaterial
  read_material(const hdf5::Group &g)
  {
    GrainMaterial m;
    m.size_ratio        = g.double_attribute("size_ratio");
    m.size_distribution = g.string_attribute("size_distribution");
    m.friction          = g.double_attribute("friction");
    m.adhesion_rule     = g.string_attribute("adhesion_rule");
    m.break_distance    = g.double_attribute("break_distance");
    return m;
  }

  std::string
  material_json(const GrainMaterial &m)
  {
    using json::number;
    using json::quoted;
    return "{\n    \"size_ratio\": " + number(m.size_ratio) +
           ",\n    \"size_distribution\": " + quoted(m.size_distribution) +
           ",\n    \"friction\": " + number(m.friction) +
           ",\n    \"adhesion_rule\": " + quoted(m.adhesion_rule) +
           ",\n    \"break_distance\": " + number(m.break_distance) + "\n  }";
  }
} // namespace cohflow::coupling
