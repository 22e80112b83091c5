// The engine's checkpoint: ContactDynamics::save_state() and load_state(),
// with the layouts of older formats that are still read.

#include <dem/binary_io.h>
#include <dem/contact_dynamics.h>

#include <cstdint>
#include <stdexcept>

namespace cohflow::dem
{
  // v5 added the NLGS acceleration to the settings; v4 added the adhesion
  // rule and the pairs' bonds; v4 and v3 (gap-tolerance rule only, no
  // bonds) are still read.
  namespace
  {
    const char *const engine_tag    = "cohflow::dem::ContactDynamics v5";
    const char *const engine_tag_v4 = "cohflow::dem::ContactDynamics v4";
    const char *const engine_tag_v3 = "cohflow::dem::ContactDynamics v3";

    /// SolverSettings as v3 and v4 wrote them (no acceleration).
    struct SolverSettingsV4
    {
      double       time_step, friction, tolerance, max_to_mean_ratio;
      unsigned int max_sweeps;
      bool         alternate_directions;
      SweepOrder   sweep_order;
      double       relaxation, neighbour_margin, contact_alert;
      double       overlap_recovery, periodic_width;
    };

    void
    read_settings(std::istream &in, SolverSettings &s, bool v5)
    {
      if (v5)
        return binary::read_struct(in, s);
      SolverSettingsV4 old;
      binary::read_struct(in, old);
      s                      = SolverSettings();
      s.time_step            = old.time_step;
      s.friction             = old.friction;
      s.tolerance            = old.tolerance;
      s.max_to_mean_ratio    = old.max_to_mean_ratio;
      s.max_sweeps           = old.max_sweeps;
      s.alternate_directions = old.alternate_directions;
      s.sweep_order          = old.sweep_order;
      s.relaxation           = old.relaxation;
      s.neighbour_margin     = old.neighbour_margin;
      s.contact_alert        = old.contact_alert;
      s.overlap_recovery     = old.overlap_recovery;
      s.periodic_width       = old.periodic_width;
    }

    /// One member of every record, written as the array it was before the
    /// records were packed: the checkpoint format does not depend on the
    /// packing.
    template <typename Record, typename T>
    void
    write_member(std::ostream              &out,
                 const std::vector<Record> &records,
                 T Record::*member)
    {
      std::vector<T> v(records.size());
      for (std::size_t k = 0; k < v.size(); ++k)
        v[k] = records[k].*member;
      binary::write(out, v);
    }

    /// Inverse of write_member(); the @p first member read sizes the
    /// records, the others must match it.
    template <typename Record, typename T>
    void
    read_member(std::istream        &in,
                std::vector<Record> &records,
                T Record::*member,
                bool       first)
    {
      std::vector<T> v;
      binary::read(in, v);
      if (first)
        records.assign(v.size(), Record());
      else if (v.size() != records.size())
        throw std::runtime_error("checkpoint: inconsistent array sizes");
      for (std::size_t k = 0; k < v.size(); ++k)
        records[k].*member = v[k];
    }

    /// The engine's code of the rule (its AdhesionRule value), checked
    /// against the rule table.
    AdhesionRule
    read_adhesion_rule(std::istream &in)
    {
      std::uint32_t code = 0;
      binary::read(in, code);
      const auto rule = static_cast<AdhesionRule>(code);
      if (!is_named(rule))
        throw std::runtime_error("checkpoint: unknown adhesion rule");
      return rule;
    }

    /// The pairs of a v3 checkpoint: no bonds (the rule had no memory).
    void
    read_pairs_without_bonds(std::istream &in, storage::PairArrays &pairs)
    {
      for (auto *v : {&pairs.i, &pairs.j})
        binary::read(in, *v);
      for (auto *v : {&pairs.r_n, &pairs.r_t})
        binary::read(in, *v);
      binary::read(in, pairs.order);
      pairs.bond_gap.assign(pairs.i.size(), unbonded);
    }

    void
    read_contacts(std::istream &in, storage::ContactArrays &contacts)
    {
      // The first member read of either record sizes its array.
      bool hot_sized = false, coupling_sized = false;
      contacts.for_each([&](auto &v) { binary::read(in, v); },
                        [&](auto &records, auto member) {
                          bool &sized = static_cast<const void *>(&records) ==
                                            &contacts.hot ?
                                          hot_sized :
                                          coupling_sized;
                          read_member(in, records, member, !sized);
                          sized = true;
                        });
      if (contacts.coupling.size() != contacts.hot.size() ||
          contacts.general.size() != contacts.hot.size())
        throw std::runtime_error("checkpoint: inconsistent array sizes");
    }
  } // namespace

  void
  ContactDynamics::save_state(std::ostream &out) const
  {
    auto &self = const_cast<ContactDynamics &>(*this);
    binary::write_tag(out, engine_tag);
    binary::write_struct(out, settings_);
    binary::write(out, adhesion_on_);
    binary::write(out, chi_);
    binary::write(out, adhesion_range_);
    binary::write(out, static_cast<std::uint32_t>(adhesion_rule_));
    binary::write(out, gravity_on_);
    binary::write(out, gravity_.x());
    binary::write(out, gravity_.y());
    binary::write(out, time_);
    binary::write(out, pairs_valid_);
    binary::write_struct(out, last_step_);
    binary::write_struct(out, summary_);
    const auto put = [&](auto &v) { binary::write(out, v); };
    self.body_.for_each(put, [&](auto member) {
      write_member(out, body_.hot, member);
    });
    self.disk_.for_each(put);
    self.pair_.for_each(put);
    self.contact_.for_each(put, [&](const auto &records, auto member) {
      write_member(out, records, member);
    });
    binary::write_tag(out, "end ContactDynamics");
  }

  void
  ContactDynamics::load_state(std::istream &in)
  {
    const auto version =
      binary::expect_tag_among(in, {engine_tag, engine_tag_v4, engine_tag_v3});
    const bool v3 = version == 2;
    read_settings(in, settings_, version == 0);
    binary::read(in, adhesion_on_);
    binary::read(in, chi_);
    binary::read(in, adhesion_range_);
    adhesion_rule_ =
      v3 ? adhesion_rule_before_rules_existed : read_adhesion_rule(in);
    binary::read(in, gravity_on_);
    double gx = 0, gy = 0;
    binary::read(in, gx);
    binary::read(in, gy);
    gravity_ = {gx, gy};
    binary::read(in, time_);
    binary::read(in, pairs_valid_);
    binary::read_struct(in, last_step_);
    binary::read_struct(in, summary_);
    const auto get   = [&](auto &v) { binary::read(in, v); };
    bool       first = true;
    body_.for_each(get, [&](auto member) {
      read_member(in, body_.hot, member, first);
      first = false;
    });
    disk_.for_each(get);
    if (v3)
      read_pairs_without_bonds(in, pair_);
    else
      pair_.for_each(get);
    read_contacts(in, contact_);
    binary::expect_tag(in, "end ContactDynamics");
  }
} // namespace cohflow::dem
