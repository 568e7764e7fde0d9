#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "lib/error.h"
#include "lib/model/effects_catalog.h"
#include "lib/model/model_toml.h"
#include "test_helpers.h"

namespace emadiag {
namespace {

using testing::error_of;

TEST(EmaModel, BaseHasExactlyTheInterfaceParameters) {
  const EmaModel base;
  const std::vector<std::string> expected{"screw_lead_m",
                                          "torque_constant_Nm_A",
                                          "inertia_kg_m2",
                                          "efficiency",
                                          "viscous_friction_Nm_s_rad",
                                          "winding_resistance_ohm",
                                          "winding_heat_capacity_J_K",
                                          "winding_thermal_resistance_K_W",
                                          "nut_heat_capacity_J_K",
                                          "nut_thermal_resistance_K_W",
                                          "ambient_temperature_K"};
  ASSERT_EQ(base.parameters().size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k)
    EXPECT_EQ(base.parameters().all()[k].name, expected[k]);
  EXPECT_TRUE(base.effects().empty());
  // Bounds of doc/model.md's base parameters.
  const Parameter& lead = *base.parameters().find("screw_lead_m");
  EXPECT_EQ(lead.min, 0.001);
  EXPECT_EQ(lead.max, 0.025);
  EXPECT_EQ(base.parameters().find("torque_constant_Nm_A")->min, 0.02);
  EXPECT_EQ(base.parameters().find("inertia_kg_m2")->max, 0.1);
  EXPECT_EQ(base.parameters().find("efficiency")->min, 0.2);
}

// Every effect of the catalog, and only those, in doc/model.md's table of effects, each with its
// description.
TEST(EffectsCatalog, EveryEffectIsDocumentedAndEveryDocumentedEffectExists) {
  const std::string model_md =
      testing::read_text(std::string(EMADIAG_SOURCE_DIR) + "/doc/model.md");
  const std::size_t section = model_md.find("\n## The effects catalog");
  ASSERT_NE(section, std::string::npos);
  const std::string doc = model_md.substr(section, model_md.find("\n## ", section + 1) - section);
  std::vector<std::string> documented;
  for (std::size_t at = doc.find("\n| `"); at != std::string::npos;
       at = doc.find("\n| `", at + 1)) {
    const std::size_t begin = at + 4, end = doc.find('`', begin);
    documented.push_back(doc.substr(begin, end - begin));
  }
  std::vector<std::string> catalog;
  for (const Effect* e : effects_catalog()) {
    catalog.emplace_back(e->name());
    EXPECT_FALSE(e->summary().empty()) << e->name();
    EXPECT_FALSE(e->excitation().empty()) << e->name();
    EXPECT_FALSE(e->parameters().empty()) << e->name();
    for (const ParameterSpec& p : e->parameters()) {
      EXPECT_LE(p.min, p.default_value) << p.name;
      EXPECT_LE(p.default_value, p.max) << p.name;
      EXPECT_FALSE(p.description.empty()) << p.name;
      EXPECT_NE(doc.find(fmt::format("`{}`", p.name)), std::string::npos) << p.name;
    }
  }
  std::sort(documented.begin(), documented.end());
  std::sort(catalog.begin(), catalog.end());
  EXPECT_EQ(documented, catalog);
  const std::string message = error_of([] { find_effect("magic_friction"); });
  EXPECT_NE(message.find("magic_friction"), std::string::npos);
  EXPECT_NE(message.find(effects_catalog().front()->name()), std::string::npos);
}

// What the code outside lib/model learns from an effect's declaration, held against what the
// effect's terms do, for every effect of the catalog. At operating points across both directions,
// speeds low and high, both power-flow directions and several rotor angles:
//  - an amplitude (or play) at its absent value, with the rest at their defaults and absent
//    values, leaves the base model's terms (the effect vanishes where it says);
//  - moving an amplitude changes some term; a shape changes none while the amplitudes are absent
//    (unless the effect shapes the base model), and some once they are not;
//  - a thermal parameter never changes a term the speed's dynamics read, a mechanical one never
//    one only the temperatures read;
//  - the play changes only the dead zone;
//  - the flags that name a parameter name one of the effect's own.
class EffectDeclaration : public ::testing::TestWithParam<const Effect*> {
 protected:
  static std::vector<EmaOperatingPoint<double>> operating_points() {
    std::vector<EmaOperatingPoint<double>> out;
    for (double theta : {0.0, 0.3, 1.7, 4.1})
      for (double omega : {-40.0, -3.0, -0.2, 0.2, 3.0, 40.0})
        for (double force : {-2000.0, 1500.0})
          out.push_back(
              {theta, 0.00508 * theta / (2 * M_PI), omega, 4.0, force, 340.0, 320.0, 294.26});
    return out;
  }
  static EmaTerms<double> base_terms(const EmaOperatingPoint<double>& x) {
    EmaTerms<double> t;
    t.efficiency_drive = t.efficiency_backdrive = 0.9;  // the base's efficiency
    t.friction_torque = 1e-3 * x.omega;
    t.conservative_torque = 0.0;
    t.winding_resistance = 0.3;
    t.winding_nut_conductance = 0.0;
    t.unmeasured_load_force = 0.0;
    t.power_flow_width = kPowerFlowSmoothing;
    t.power_flow_centre = 0.0;
    return t;
  }
  // The effect's terms at x with parameter values p.
  EmaTerms<double> terms(const std::vector<double>& p, const EmaOperatingPoint<double>& x) const {
    EmaTerms<double> t = base_terms(x);
    GetParam()->apply(p, x, t);
    return t;
  }
  // The terms the speed's dynamics read, and those only the temperatures read.
  static std::vector<double> mechanical(const EmaTerms<double>& t) {
    return {t.efficiency_drive,    t.efficiency_backdrive,  t.friction_torque,
            t.conservative_torque, t.unmeasured_load_force, t.power_flow_width,
            t.power_flow_centre,   t.backlash_gap};
  }
  static std::vector<double> thermal(const EmaTerms<double>& t) {
    return {t.winding_resistance, t.winding_nut_conductance};
  }
  // Largest difference over the operating points of the selected terms between p and q;
  // conductances of 1e-4 W/K (a heat path of 1e4 K/W, the coupling's absent value) count as none.
  double largest_change(const std::vector<double>& p, const std::vector<double>& q,
                        std::vector<double> (*select)(const EmaTerms<double>&)) const {
    double d = 0;
    for (const EmaOperatingPoint<double>& x : operating_points()) {
      const std::vector<double> a = select(terms(p, x)), b = select(terms(q, x));
      for (std::size_t k = 0; k < a.size(); ++k) d = std::max(d, std::abs(a[k] - b[k]));
    }
    return d;
  }
  double change(const std::vector<double>& p, const std::vector<double>& q) const {
    return std::max(largest_change(p, q, mechanical), largest_change(p, q, thermal));
  }
  // Each parameter's value where the effect vanishes (shapes at their defaults).
  std::vector<double> absent() const {
    std::vector<double> p;
    for (const ParameterSpec& s : GetParam()->parameters())
      p.push_back(s.is_shape() ? s.default_value : !s.absent_at.empty() ? 0.9 : s.absent_value);
    return p;
  }
  // An amplitude's typical value where that is not its absent one, else a value a tenth of the
  // bounds' span away from v, inside them.
  static double moved(const ParameterSpec& s, double v) {
    if (!s.is_shape() && s.default_value != v) return s.default_value;
    const double step = 0.1 * (s.max - s.min);
    return v + step <= s.max ? v + step : v - step;
  }
};

TEST_P(EffectDeclaration, EachRoleHoldsInTheEffectsTerms) {
  const Effect& e = *GetParam();
  const std::span<const ParameterSpec> specs = e.parameters();
  constexpr double kNone = 1e-3;  // below any term's resolution here (the coupling's 1e-4 W/K)
  const std::vector<double> off = absent();
  for (const ParameterSpec& s : specs)
    EXPECT_TRUE(s.is_shape() || !std::isnan(s.absent_value) || !s.absent_at.empty())
        << s.name << ": an amplitude needs an absent value";
  for (const EmaOperatingPoint<double>& x : operating_points()) {
    const std::vector<double> a = mechanical(terms(off, x)), b = mechanical(base_terms(x));
    const std::vector<double> at = thermal(terms(off, x)), bt = thermal(base_terms(x));
    for (std::size_t k = 0; k < a.size(); ++k)
      EXPECT_NEAR(a[k], b[k], 1e-12) << e.name() << " term " << k;
    for (std::size_t k = 0; k < at.size(); ++k) EXPECT_NEAR(at[k], bt[k], kNone) << e.name();
  }
  std::vector<double> on = off;  // every amplitude moved off its absent value
  for (std::size_t j = 0; j < specs.size(); ++j)
    if (!specs[j].is_shape()) on[j] = moved(specs[j], off[j]);
  for (std::size_t j = 0; j < specs.size(); ++j) {
    const ParameterSpec& s = specs[j];
    std::vector<double> p = off, q = on;
    p[j] = moved(s, off[j]);
    q[j] = moved(s, on[j]);
    switch (s.role) {
      case ParameterRole::amplitude:
        EXPECT_GT(change(off, p), kNone) << s.name << " moved changes nothing";
        break;
      case ParameterRole::shape:
        if (!e.traits().shapes_the_base_model) {
          EXPECT_LT(change(off, p), kNone) << s.name << " acts while the effect is absent";
        }
        EXPECT_GT(change(on, q), kNone) << s.name << " changes nothing";
        break;
      case ParameterRole::kinematic_play: {
        double gap = 0;
        for (const EmaOperatingPoint<double>& x : operating_points())
          gap = std::max(gap, std::abs(terms(p, x).backlash_gap - terms(off, x).backlash_gap));
        EXPECT_GT(gap, 0.0) << s.name;
        std::vector<double> p_terms = mechanical(terms(p, operating_points()[5]));
        p_terms.pop_back();  // all but the dead zone
        std::vector<double> o_terms = mechanical(terms(off, operating_points()[5]));
        o_terms.pop_back();
        EXPECT_EQ(p_terms, o_terms) << s.name << " changes more than the dead zone";
        EXPECT_LT(largest_change(off, p, thermal), kNone) << s.name;
        break;
      }
      case ParameterRole::kinematic_flank:  // the kinematic parity reads it, no term does
        EXPECT_EQ(change(on, q), 0.0) << s.name;
        EXPECT_EQ(std::string_view(e.name()), "backlash") << s.name;
        break;
    }
    const auto moves = s.is_thermal() ? mechanical : thermal;
    EXPECT_EQ(largest_change(on, q, moves), 0.0)
        << s.name << (s.is_thermal() ? " moves the mechanics" : " moves a thermal term");
    EXPECT_TRUE(s.refit_grid.empty() || s.is_shape()) << s.name;
    EXPECT_FALSE(s.refitted_with_effects) << s.name << ": only the base's parameters are";
  }
  const auto own = [&](std::string_view name) {
    return std::any_of(specs.begin(), specs.end(),
                       [&](const ParameterSpec& s) { return s.name == name; });
  };
  const EffectTraits t = e.traits();
  if (!t.periods_per_rev_parameter.empty()) {
    EXPECT_TRUE(own(t.periods_per_rev_parameter)) << e.name();
  }
  if (t.impacts_the_structure) {
    EXPECT_TRUE(own(t.periods_per_rev_parameter)) << e.name();
    EXPECT_NE(parameter_with_role(e, ParameterRole::amplitude), nullptr) << e.name();
  }
  for (const ParameterSpec& s : specs) {
    if (!s.absent_at.empty()) {
      EXPECT_TRUE(EmaModel().parameters().has(s.absent_at)) << s.name;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Catalog, EffectDeclaration,
                         ::testing::ValuesIn(effects_catalog().begin(), effects_catalog().end()),
                         [](const ::testing::TestParamInfo<const Effect*>& info) {
                           return std::string(info.param->name());
                         });

// The base model's own declarations: a thermal parameter never moves the shaft's acceleration, a
// mechanical one does; the refit groups are of one domain each.
TEST(EffectsCatalog, BaseParametersDomainsAndRefitGroups) {
  const EmaModel base;
  const EmaState<double> x{1.3, 20.0, 330.0, 320.0};
  const EmaInputs<double> u{4.0, 1500.0};
  const double omega_dot = base.rates(x, u).derivative.omega;
  for (const Parameter& p : base.parameters().all()) {
    EmaModel m;
    m.parameters().set_value(p.name, p.value + 0.1 * (p.max - p.value));
    const double moved = m.rates(x, u).derivative.omega;
    if (p.is_thermal()) {
      EXPECT_EQ(moved, omega_dot) << p.name;
    } else {
      EXPECT_GT(std::abs(moved - omega_dot), 1e-9 * std::abs(omega_dot)) << p.name;
    }
  }
  EXPECT_EQ(parameters_refitted_with(ParameterDomain::mechanical),
            (std::vector<std::string>{"torque_constant_Nm_A", "inertia_kg_m2", "efficiency",
                                      "viscous_friction_Nm_s_rad"}));
  EXPECT_EQ(parameters_refitted_with(ParameterDomain::thermal),
            (std::vector<std::string>{"winding_resistance_ohm", "winding_thermal_resistance_K_W",
                                      "nut_thermal_resistance_K_W"}));
}

TEST(EmaModel, EffectsKeepCatalogOrderAndValues) {
  EmaModel m({"spall", "coulomb_friction"});
  m.parameters().set_value("coulomb_friction_Nm", 0.3);
  m.add_effect("efficiency_asymmetry");
  EXPECT_EQ(m.effect_names(),
            (std::vector<std::string>{"coulomb_friction", "efficiency_asymmetry", "spall"}));
  EXPECT_EQ(m.parameter("coulomb_friction_Nm"), 0.3);
  const std::string twice = error_of([&] { m.add_effect("spall"); });
  EXPECT_NE(twice.find("already"), std::string::npos);
}

// EmaModel::input_gains (the identification's bias compensation) against central differences of
// omega' in the current and the load, with every effect of the catalog in the model and an
// aiding load (different efficiencies by direction): in both power-flow directions and inside
// the blend around the switch (tau_s omega ~ 1 W).
TEST(EmaModel, InputGainsAreTheRatesDerivatives) {
  std::vector<std::string> all;
  for (const Effect* e : effects_catalog()) all.push_back(std::string(e->name()));
  EmaModel m(all);
  m.parameters().set_value("backdrive_efficiency", 0.7);
  m.parameters().set_value("jam_efficiency_factor", 0.8);
  m.parameters().set_value("power_flow_width_W", 2.5);  // a switch of its own, off-centre
  m.parameters().set_value("power_flow_centre_W", -0.4);
  const std::vector<double> p = m.parameters().values();
  for (const auto& [omega, force] : std::vector<std::pair<double, double>>{
           {40.0, 3000.0}, {40.0, -3000.0}, {-15.0, 2000.0}, {0.3, 2000.0}, {-0.1, -1500.0}}) {
    const EmaState<double> x{1.3, omega, 330.0, 320.0};
    const EmaInputs<double> g = m.input_gains<double>(p, x, EmaInputs<double>{4.0, force});
    const auto omega_dot = [&](double i, double f) {
      return m.rates<double>(p, x, EmaInputs<double>{i, f}).derivative.omega;
    };
    const double di = 1e-4, df = 1e-3;
    const double fd_i = (omega_dot(4.0 + di, force) - omega_dot(4.0 - di, force)) / (2 * di);
    const double fd_f = (omega_dot(4.0, force + df) - omega_dot(4.0, force - df)) / (2 * df);
    EXPECT_NEAR(g.current, fd_i, 1e-7 * std::abs(fd_i)) << omega << " rad/s, " << force << " N";
    EXPECT_NEAR(g.load_force, fd_f, 1e-6 * std::abs(fd_f)) << omega << " rad/s, " << force << " N";
  }
}

// unmeasured_load adds F0 + k x to the measured load: the rates with it and no load measured are
// those of the base model under that load, at the rod position the angle makes, in both
// power-flow directions.
TEST(EmaModel, AnUnmeasuredLoadActsAsTheSameMeasuredLoad) {
  EmaModel m({"unmeasured_load"});
  m.parameters().set_value("unmeasured_load_N", 250.0);
  m.parameters().set_value("unmeasured_load_stiffness_N_per_m", 3e5);
  const EmaModel base;
  EXPECT_TRUE(m.models_the_load());
  EXPECT_FALSE(base.models_the_load());
  for (const auto& [theta, omega] :
       std::vector<std::pair<double, double>>{{2.0, 40.0}, {-8.0, 40.0}, {2.0, -30.0}}) {
    const EmaState<double> x{theta, omega, 330.0, 320.0};
    const double force = 250.0 + 3e5 * base.rod_per_radian() * theta;
    const EmaRates<double> a = m.rates(x, EmaInputs<double>{4.0, 0.0});
    const EmaRates<double> b = base.rates(x, EmaInputs<double>{4.0, force});
    EXPECT_NEAR(a.derivative.omega, b.derivative.omega, 1e-9 * std::abs(b.derivative.omega));
    EXPECT_NEAR(a.power.screw_loss, b.power.screw_loss, 1e-9 * std::abs(b.power.screw_loss));
    EXPECT_NEAR(a.power.mechanical, b.power.mechanical, 1e-9 * std::abs(b.power.mechanical));
  }
}

// The catalog's effects whose flag is set.
std::vector<const Effect*> effects_with(bool (Effect::*flag)() const) {
  std::vector<const Effect*> out;
  for (const Effect* e : effects_catalog())
    if ((e->*flag)()) out.push_back(e);
  return out;
}

// omega' [rad/s^2] of m at shaft speed omega [rad/s] under 4 A and a load `force` [N].
double omega_dot(const EmaModel& m, double omega, double force) {
  return m.rates(EmaState<double>{1.3, omega, 330.0, 320.0}, EmaInputs<double>{4.0, force})
      .derivative.omega;
}

// The base model with e at its defaults, its first parameter (its amplitude) times scale.
EmaModel with_amplitude(const Effect& e, double scale) {
  EmaModel m({std::string(e.name())});
  const ParameterSpec& amplitude = e.parameters()[0];
  m.parameters().set_value(std::string(amplitude.name), amplitude.default_value * scale);
  return m;
}

// needs_back_driven_power() is the physics: such an effect leaves the rates unchanged while the
// load opposes the motion (tau_s omega = 97 W, beyond the blend) and changes them while it aids.
TEST(EmaModel, AnEffectThatNeedsBackDrivenPowerActsOnlyWhenTheLoadAids) {
  const std::vector<const Effect*> flagged = effects_with(&Effect::needs_back_driven_power);
  for (const Effect* e : flagged) {
    const EmaModel a = with_amplitude(*e, 1.0), b = with_amplitude(*e, 0.9);
    EXPECT_EQ(omega_dot(a, 40.0, 3000.0), omega_dot(b, 40.0, 3000.0)) << e->name();
    EXPECT_GT(std::abs(omega_dot(a, 40.0, -3000.0) - omega_dot(b, 40.0, -3000.0)), 1.0)
        << e->name();
  }
  EXPECT_EQ(flagged.size(), 1u);  // efficiency_asymmetry
  EXPECT_TRUE(find_effect("efficiency_asymmetry").needs_back_driven_power());
  EXPECT_FALSE(find_effect("coulomb_friction").needs_back_driven_power());
}

// acts_at_low_speed_only() is the physics too: such an effect leaves the rates unchanged at a
// speed 40 times its shape speed (exp(-1600) underflows) and changes them at a fifth of it.
TEST(EmaModel, AnEffectThatActsAtLowSpeedOnlyVanishesAtSpeed) {
  const std::vector<const Effect*> flagged = effects_with(&Effect::acts_at_low_speed_only);
  for (const Effect* e : flagged) {
    const EmaModel a = with_amplitude(*e, 1.0), b = with_amplitude(*e, 0.5);
    EXPECT_EQ(omega_dot(a, 200.0, 3000.0), omega_dot(b, 200.0, 3000.0)) << e->name();
    EXPECT_GT(std::abs(omega_dot(a, 1.0, 3000.0) - omega_dot(b, 1.0, 3000.0)), 1.0) << e->name();
  }
  EXPECT_EQ(flagged.size(), 1u);  // stribeck_friction
  EXPECT_TRUE(find_effect("stribeck_friction").acts_at_low_speed_only());
  EXPECT_FALSE(find_effect("coulomb_friction").acts_at_low_speed_only());
}

// mimics_efficiency_under_opposing_load() is the physics as well: at a constant load F0 that
// opposes the motion, the effect at its default is the base model with another efficiency,
// 1/eta' = 1/eta + tau_c / (l F0 / 2 pi), in both directions of motion; at another load level
// the two differ.
TEST(EmaModel, AnEffectThatMimicsEfficiencyUnderAnOpposingLoadIsOneAtOneLevel) {
  const std::vector<const Effect*> flagged =
      effects_with(&Effect::mimics_efficiency_under_opposing_load);
  for (const Effect* e : flagged) {
    const EmaModel with = with_amplitude(*e, 1.0);
    const double f0 = 3000.0, tau = with.rod_per_radian() * f0;
    EmaModel efficiency_only;
    efficiency_only.parameters().set_value(
        "efficiency", 1.0 / (1.0 / 0.9 + e->parameters()[0].default_value / tau));
    for (double sign : {1.0, -1.0}) {
      const double a = omega_dot(with, sign * 40.0, sign * f0);
      EXPECT_NEAR(a, omega_dot(efficiency_only, sign * 40.0, sign * f0), 1e-9 * std::abs(a))
          << e->name();
    }
    EXPECT_GT(
        std::abs(omega_dot(with, 40.0, 0.5 * f0) - omega_dot(efficiency_only, 40.0, 0.5 * f0)), 1.0)
        << e->name();
  }
  EXPECT_EQ(flagged.size(), 1u);  // coulomb_friction
  EXPECT_TRUE(find_effect("coulomb_friction").mimics_efficiency_under_opposing_load());
  EXPECT_FALSE(find_effect("stribeck_friction").mimics_efficiency_under_opposing_load());
}

TEST(ModelToml, RoundTripIsExact) {
  EmaModel m({"coulomb_friction", "thermal_coupling"});
  m.parameters().set("torque_constant_Nm_A", 0.4123456789012345, 0.01, 10.0);
  m.parameters().set_value("coulomb_friction_Nm", 1.0 / 3.0);
  const EmaModel back = parse_model_toml(model_to_toml(m), "mem.toml");
  EXPECT_EQ(back.effect_names(), m.effect_names());
  ASSERT_EQ(back.parameters().size(), m.parameters().size());
  for (std::size_t k = 0; k < m.parameters().size(); ++k) {
    EXPECT_EQ(back.parameters().all()[k].value, m.parameters().all()[k].value);
    EXPECT_EQ(back.parameters().all()[k].min, m.parameters().all()[k].min);
    EXPECT_EQ(back.parameters().all()[k].max, m.parameters().all()[k].max);
  }
  EXPECT_EQ(model_to_toml(back), model_to_toml(m));
}

TEST(ModelToml, InterfaceExampleAndBareNumbers) {
  const EmaModel m = parse_model_toml(
      "[model]\neffects = [\"coulomb_friction\"]\n[parameters]\n"
      "torque_constant_Nm_A = { value = 0.40, min = 0.01, max = 10.0 }\ninertia_kg_m2 = 3e-4\n",
      "example.toml");
  EXPECT_EQ(m.parameter("torque_constant_Nm_A"), 0.40);
  EXPECT_EQ(m.parameters().find("torque_constant_Nm_A")->min, 0.01);
  EXPECT_EQ(m.parameter("inertia_kg_m2"), 3e-4);
  EXPECT_EQ(m.parameters().find("inertia_kg_m2")->max, 0.1);  // default bounds kept
  EXPECT_TRUE(m.has_effect("coulomb_friction"));
}

// Characters beyond ASCII in comments and strings (TOML allows them there) read; outside them
// they are refused before toml++ sees them (toml_file.h; issue 32 item 8).
TEST(ModelToml, CharactersBeyondAsciiInCommentsAndStringsRead) {
  const EmaModel m = parse_model_toml(
      "# friction \xc2\xb5 and \xc3\xa9 \xcc\xaa\n[model]\neffects = [\"coulomb_friction\"] # "
      "\xc3\xbc\n[parameters]\n\"coulomb_friction_Nm\" = 0.1 # 'quoted \"\xcc\xaa\"'\n",
      "utf8.toml");
  EXPECT_EQ(m.parameter("coulomb_friction_Nm"), 0.1);
}

using BadModel = testing::BadInputCase;
class ModelTomlBadInput : public ::testing::TestWithParam<BadModel> {};

TEST_P(ModelTomlBadInput, ErrorNamesTheFieldAndWhatIsAllowed) {
  const std::string message = error_of([&] { parse_model_toml(GetParam().text, "bad.toml"); });
  EXPECT_NE(message.find("bad.toml"), std::string::npos) << message;
  testing::expect_mentions(message, GetParam());
}

INSTANTIATE_TEST_SUITE_P(
    EveryCaseOfInterfaces2, ModelTomlBadInput,
    ::testing::Values(
        BadModel{"unknown_effect",
                 "[model]\neffects = [\"warp_drive\"]\n",
                 {"bad.toml:2", "warp_drive", "coulomb_friction, stribeck_friction"}},
        BadModel{"unknown_parameter",
                 "[parameters]\nflux_capacitance = 1.0\n",
                 {"bad.toml:2", "flux_capacitance", "screw_lead_m"}},
        BadModel{"effect_parameter_without_effect",
                 "[parameters]\ncoulomb_friction_Nm = 0.1\n",
                 {"coulomb_friction_Nm", "effects []"}},
        BadModel{"outside_bounds",
                 "[parameters]\nefficiency = 1.5\n",
                 {"bad.toml:2", "efficiency", "[0.2, 0.99]"}},
        BadModel{"min_above_max",
                 "[parameters]\nefficiency = { value = 0.5, min = 0.9, max = 0.3 }\n",
                 {"efficiency", "min 0.9", "max 0.3"}},
        // Bounds a file may widen, but not past physics: an efficiency of 0 divides by zero.
        BadModel{"efficiency_bound_outside_physics",
                 "[parameters]\nefficiency = { value = 0.9, min = 0.0, max = 0.99 }\n",
                 {"bad.toml:2", "efficiency", "min 0", "physical range (0, 1]"}},
        BadModel{"negative_inertia_bound",
                 "[parameters]\ninertia_kg_m2 = { value = 2e-4, min = -1.0, max = 0.1 }\n",
                 {"inertia_kg_m2", "min -1", "physical range (0, inf)"}},
        BadModel{"negative_friction_bound",
                 "[model]\neffects = [\"coulomb_friction\"]\n[parameters]\n"
                 "coulomb_friction_Nm = { value = 0.1, min = -1.0, max = 5.0 }\n",
                 {"coulomb_friction_Nm", "physical range [0, inf)"}},
        // Issue 32 item 5: an infinite inertia was accepted (compare then gave a 99.55 % fit),
        // and 1e-300 was blamed on the inputs later.
        BadModel{"infinite_value",
                 "[parameters]\ninertia_kg_m2 = { value = inf, min = 1e-9, max = inf }\n",
                 {"bad.toml:2", "inertia_kg_m2", "value inf", "not a finite number"}},
        BadModel{"infinite_bound",
                 "[parameters]\ninertia_kg_m2 = { value = 2e-4, min = 1e-9, max = inf }\n",
                 {"bad.toml:2", "inertia_kg_m2", "max inf", "not a finite number"}},
        BadModel{"nan_value", "[parameters]\nefficiency = nan\n", {"efficiency", "value nan"}},
        BadModel{"absurdly_small_inertia",
                 "[parameters]\ninertia_kg_m2 = { value = 1e-300, min = 1e-300, max = 0.1 }\n",
                 {"bad.toml:2", "inertia_kg_m2", "1e-300", "6 decades", "1e-12"}},
        BadModel{"absurdly_long_lead",
                 "[parameters]\nscrew_lead_m = { value = 5e5, max = 1e6 }\n",
                 {"screw_lead_m", "value 500000", "6 decades"}},
        // U+032A in a bare key sent toml++ 3.3 down a path with undefined behaviour
        BadModel{"beyond_ascii_in_a_bare_key",
                 "[parameters]\n\xcc\xaa = 1\n",
                 {"bad.toml:2:1", "beyond ASCII outside a string or comment"}},
        BadModel{"beyond_ascii_after_a_string",
                 "[model]\neffects = [\"a#\\\"\"] \xc2\xb5\n",
                 {"bad.toml:2:", "beyond ASCII"}},
        BadModel{"unknown_field",
                 "[parameters]\nefficiency = { value = 0.5, lower = 0.1 }\n",
                 {"efficiency.lower", "value, min, max"}},
        BadModel{"not_a_number", "[parameters]\nefficiency = \"high\"\n", {"efficiency", "number"}},
        BadModel{"unknown_table", "[solver]\nx = 1\n", {"solver", "model, parameters"}},
        BadModel{"unknown_model_key", "[model]\nname = \"x\"\n", {"model.name", "effects"}},
        BadModel{"duplicate_effect",
                 "[model]\neffects = [\"spall\", \"spall\"]\n",
                 {"spall", "already"}},
        BadModel{"syntax", "[model\neffects = []\n", {"bad.toml:1", "syntax"}}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(ModelToml, MissingFileAndBaseWord) {
  EXPECT_EQ(load_model("base").parameters().size(), kBaseParameterCount);
  const std::string message = error_of([] { load_model("/nonexistent/model.toml"); });
  EXPECT_NE(message.find("/nonexistent/model.toml"), std::string::npos);
}

}  // namespace
}  // namespace emadiag
