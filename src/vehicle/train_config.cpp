#include "pneushield/vehicle/train_config.hpp"

#include "pneushield/config/experiment.hpp"
#include "pneushield/config/json_reader.hpp"
#include "pneushield/core/error.hpp"

namespace pneushield::vehicle {
namespace {

template <std::size_t N>
std::array<double, N> Fixed(ObjectReader& r, const std::string& key, const std::array<double, N>& value) {
  if (!r.Has(key)) return value;
  const nlohmann::json& raw = r.Raw(key);
  if (!raw.is_array() || raw.size() != N)
    r.Fail(key, raw, "must be an array of " + std::to_string(N) + " numbers");
  std::array<double, N> out{};
  for (std::size_t i = 0; i < N; ++i) {
    if (!raw[i].is_number())
      throw InputError(r.PathOf(key) + "[" + std::to_string(i) + "] = " + DescribeJson(raw[i]) + ": must be a number");
    out[i] = raw[i].get<double>();
  }
  return out;
}

// A number or null (null = absent value).
std::optional<double> Nullable(ObjectReader& r, const std::string& key, const std::optional<double>& value) {
  if (!r.Has(key)) return value;
  if (r.Raw(key).is_null()) return std::nullopt;
  return r.Number(key, 0.0);
}

nlohmann::json NullableJson(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(); }

std::array<double, 2> Pair(const nlohmann::json& raw, const std::string& path) {
  if (!raw.is_array() || raw.size() != 2 || !raw[0].is_number() || !raw[1].is_number())
    throw InputError(path + " = " + DescribeJson(raw) + ": must be a [y, z] pair of numbers");
  return {raw[0].get<double>(), raw[1].get<double>()};
}

}  // namespace

TrainParams ParseTrainParams(const nlohmann::json& section, const std::string& path) {
  TrainParams p;
  ObjectReader r(section, path);
  p.cars = r.StringArray("cars", p.cars);
  p.car_length_m = r.Number("car_length_m", p.car_length_m);
  const std::string travel = r.String("travel_direction", ToString(p.travel));
  if (travel == "forward") p.travel = TravelDirection::kForward;
  else if (travel == "backward") p.travel = TravelDirection::kBackward;
  else r.Fail("travel_direction", travel, "unknown direction (valid: forward = the first car leads, backward = the last)");
  if (auto o = r.Object("carbody")) {
    p.carbody.mass_kg = o->Number("mass_kg", p.carbody.mass_kg);
    p.carbody.inertia_kg_m2 = Fixed(*o, "inertia_kg_m2", p.carbody.inertia_kg_m2);
    p.carbody.cg_height_m = o->Number("cg_height_m", p.carbody.cg_height_m);
    p.carbody.floor_height_m = o->Number("floor_height_m", p.carbody.floor_height_m);
    o->Finish({"mass_kg", "inertia_kg_m2", "cg_height_m", "floor_height_m"});
  }
  if (auto o = r.Object("bogie")) {
    auto& b = p.bogie;
    b.mass_kg = o->Number("mass_kg", b.mass_kg);
    b.inertia_kg_m2 = Fixed(*o, "inertia_kg_m2", b.inertia_kg_m2);
    b.cg_height_m = o->Number("cg_height_m", b.cg_height_m);
    b.semi_distance_m = o->Number("semi_distance_m", b.semi_distance_m);
    b.semi_wheelbase_m = o->Number("semi_wheelbase_m", b.semi_wheelbase_m);
    b.motor_extra_mass_kg = o->Number("motor_extra_mass_kg", b.motor_extra_mass_kg);
    b.motor_scale_inertia = o->Bool("motor_scale_inertia", b.motor_scale_inertia);
    o->Finish({"mass_kg", "inertia_kg_m2", "cg_height_m", "semi_distance_m", "semi_wheelbase_m", "motor_extra_mass_kg",
               "motor_scale_inertia"});
  }
  if (auto o = r.Object("wheelset")) {
    auto& w = p.wheelset;
    w.mass_kg = o->Number("mass_kg", w.mass_kg);
    w.inertia_kg_m2 = Fixed(*o, "inertia_kg_m2", w.inertia_kg_m2);
    w.wheel_radius_m = o->Number("wheel_radius_m", w.wheel_radius_m);
    w.half_gauge_m = o->Number("half_gauge_m", w.half_gauge_m);
    o->Finish({"mass_kg", "inertia_kg_m2", "wheel_radius_m", "half_gauge_m"});
  }
  if (auto o = r.Object("contact")) {
    auto& c = p.contact;
    c.conicity = o->Number("conicity", c.conicity);
    c.f11_N = o->Number("f11_N", c.f11_N);
    c.f22_N = o->Number("f22_N", c.f22_N);
    c.f23_N_m = o->Number("f23_N_m", c.f23_N_m);
    c.f33_N_m2 = o->Number("f33_N_m2", c.f33_N_m2);
    c.gravitational_stiffness = o->Bool("gravitational_stiffness", c.gravitational_stiffness);
    o->Finish({"conicity", "f11_N", "f22_N", "f23_N_m", "f33_N_m2", "gravitational_stiffness"});
  }
  if (auto o = r.Object("primary")) {
    auto& pr = p.primary;
    pr.semi_span_m = o->Number("semi_span_m", pr.semi_span_m);
    if (auto c = o->Object("coil")) {
      pr.coil.k_N_per_m = Fixed(*c, "k_N_per_m", pr.coil.k_N_per_m);
      pr.coil.height_m = c->Number("height_m", pr.coil.height_m);
      pr.coil.cz_N_s_per_m = c->Number("cz_N_s_per_m", pr.coil.cz_N_s_per_m);
      c->Finish({"k_N_per_m", "height_m", "cz_N_s_per_m"});
    }
    if (auto n = o->Object("node")) {
      pr.node.k_N_per_m = Fixed(*n, "k_N_per_m", pr.node.k_N_per_m);
      pr.node.height_m = n->Number("height_m", pr.node.height_m);
      pr.node.x_from_bogie_centre_m = n->Number("x_from_bogie_centre_m", pr.node.x_from_bogie_centre_m);
      n->Finish({"k_N_per_m", "height_m", "x_from_bogie_centre_m"});
    }
    if (auto d = o->Object("vertical_damper")) {
      auto& vd = pr.vertical_damper;
      vd.c_N_s_per_m = d->Number("c_N_s_per_m", vd.c_N_s_per_m);
      vd.series_k_N_per_m = Nullable(*d, "series_k_N_per_m", vd.series_k_N_per_m);
      vd.x_from_bogie_centre_m = d->Number("x_from_bogie_centre_m", vd.x_from_bogie_centre_m);
      vd.height_m = d->Number("height_m", vd.height_m);
      d->Finish({"c_N_s_per_m", "series_k_N_per_m", "x_from_bogie_centre_m", "height_m"});
    }
    o->Finish({"semi_span_m", "coil", "node", "vertical_damper"});
  }
  if (auto o = r.Object("secondary")) {
    auto& s = p.secondary;
    if (auto a = o->Object("air_spring")) {
      s.air_spring.semi_span_m = a->Number("semi_span_m", s.air_spring.semi_span_m);
      s.air_spring.k_N_per_m = Fixed(*a, "k_N_per_m", s.air_spring.k_N_per_m);
      s.air_spring.cz_N_s_per_m = a->Number("cz_N_s_per_m", s.air_spring.cz_N_s_per_m);
      s.air_spring.top_height_m = a->Number("top_height_m", s.air_spring.top_height_m);
      s.air_spring.bottom_height_m = a->Number("bottom_height_m", s.air_spring.bottom_height_m);
      a->Finish({"semi_span_m", "k_N_per_m", "cz_N_s_per_m", "top_height_m", "bottom_height_m"});
    }
    s.anti_roll_bar_N_m_per_rad = o->Number("anti_roll_bar_N_m_per_rad", s.anti_roll_bar_N_m_per_rad);
    if (auto t = o->Object("traction_rod")) {
      s.traction_rod.k_N_per_m = t->Number("k_N_per_m", s.traction_rod.k_N_per_m);
      s.traction_rod.carbody_height_m = t->Number("carbody_height_m", s.traction_rod.carbody_height_m);
      s.traction_rod.bogie_height_m = t->Number("bogie_height_m", s.traction_rod.bogie_height_m);
      t->Finish({"k_N_per_m", "carbody_height_m", "bogie_height_m"});
    }
    if (auto l = o->Object("lateral_damper")) {
      auto& ld = s.lateral_damper;
      ld.count = l->Integer("count", ld.count);
      ld.c_N_s_per_m = l->Number("c_N_s_per_m", ld.c_N_s_per_m);
      ld.series_k_N_per_m = Nullable(*l, "series_k_N_per_m", ld.series_k_N_per_m);
      ld.carbody_height_m = l->Number("carbody_height_m", ld.carbody_height_m);
      ld.bogie_height_m = l->Number("bogie_height_m", ld.bogie_height_m);
      l->Finish({"count", "c_N_s_per_m", "series_k_N_per_m", "carbody_height_m", "bogie_height_m"});
    }
    if (auto y = o->Object("yaw_damper")) {
      auto& yd = s.yaw_damper;
      yd.c_N_s_per_m = y->Number("c_N_s_per_m", yd.c_N_s_per_m);
      yd.series_k_N_per_m = y->Number("series_k_N_per_m", yd.series_k_N_per_m);
      yd.semi_span_m = y->Number("semi_span_m", yd.semi_span_m);
      yd.height_m = y->Number("height_m", yd.height_m);
      const std::string law = y->String("law", ToString(yd.law));
      if (law != "linear" && law != "bilinear") y->Fail("law", law, "unknown yaw-damper law (valid: linear, bilinear)");
      yd.law = DamperLawFromString(law);
      yd.blow_off_velocity_m_per_s = y->Number("blow_off_velocity_m_per_s", yd.blow_off_velocity_m_per_s);
      yd.post_blow_off_c_N_s_per_m = y->Number("post_blow_off_c_N_s_per_m", yd.post_blow_off_c_N_s_per_m);
      y->Finish({"c_N_s_per_m", "series_k_N_per_m", "semi_span_m", "height_m", "law", "blow_off_velocity_m_per_s",
                 "post_blow_off_c_N_s_per_m"});
    }
    o->Finish({"air_spring", "anti_roll_bar_N_m_per_rad", "traction_rod", "lateral_damper", "yaw_damper"});
  }
  if (auto o = r.Object("intercar")) {
    auto& ic = p.intercar;
    ic.joint_lever_m = Nullable(*o, "joint_lever_m", ic.joint_lever_m);
    ic.joint_height_above_cg_m = o->Number("joint_height_above_cg_m", ic.joint_height_above_cg_m);
    if (auto c = o->Object("coupler")) {
      ic.coupler.kx_N_per_m = c->Number("kx_N_per_m", ic.coupler.kx_N_per_m);
      ic.coupler.cx_N_s_per_m = c->Number("cx_N_s_per_m", ic.coupler.cx_N_s_per_m);
      c->Finish({"kx_N_per_m", "cx_N_s_per_m"});
    }
    if (auto g = o->Object("gangway")) {
      ic.gangway.k = Fixed(*g, "k", ic.gangway.k);
      ic.gangway.c = Fixed(*g, "c", ic.gangway.c);
      g->Finish({"k", "c"});
    }
    const std::string element = o->String("element", ToString(ic.element));
    const auto& names = IntercarElementNames();
    if (std::find(names.begin(), names.end(), element) == names.end())
      o->Fail("element", element, "unknown element (valid: " + Join(names) + ")");
    ic.element = IntercarElementFromString(element);
    if (auto l = o->Object("linear_windshield")) {
      ic.linear_windshield.K_N_per_m = l->Number("K_N_per_m", ic.linear_windshield.K_N_per_m);
      ic.linear_windshield.C_N_s_per_m = l->Number("C_N_s_per_m", ic.linear_windshield.C_N_s_per_m);
      ic.linear_windshield.offset_m = l->Number("offset_m", ic.linear_windshield.offset_m);
      l->Finish({"K_N_per_m", "C_N_s_per_m", "offset_m"});
    }
    if (auto w = o->Object("windshield")) {
      ic.windshield.subunit_count = w->Integer("subunit_count", ic.windshield.subunit_count);
      if (w->Has("subunit"))
        ic.windshield.subunit = ParseSubunit(w->Raw("subunit"), w->PathOf("subunit"), ic.windshield.subunit);
      if (auto a = w->Object("ambient")) {
        ic.windshield.ambient.pressure_Pa = a->Number("pressure_Pa", ic.windshield.ambient.pressure_Pa);
        ic.windshield.ambient.temperature_K = a->Number("temperature_K", ic.windshield.ambient.temperature_K);
        a->Finish({"pressure_Pa", "temperature_K"});
      }
      if (w->Has("subunit_positions_m")) {
        const auto& list = w->Raw("subunit_positions_m");
        if (!list.is_array()) w->Fail("subunit_positions_m", list, "must be an array of [y, z] pairs (or [] for the default circle)");
        ic.subunit_positions_m.clear();
        for (std::size_t i = 0; i < list.size(); ++i)
          ic.subunit_positions_m.push_back(Pair(list[i], w->PathOf("subunit_positions_m") + "[" + std::to_string(i) + "]"));
      }
      w->Finish({"subunit_count", "subunit", "ambient", "subunit_positions_m"});
    }
    if (o->Has("dampers")) {
      const auto& list = o->Raw("dampers");
      const std::string list_path = o->PathOf("dampers");
      if (!list.is_array()) o->Fail("dampers", list, "must be an array of damper objects");
      ic.dampers.clear();
      for (std::size_t i = 0; i < list.size(); ++i) {
        const std::string item_path = list_path + "[" + std::to_string(i) + "]";
        if (!list[i].is_object()) throw InputError(item_path + " = " + DescribeJson(list[i]) + ": must be an object");
        IntercarDamper d;
        nlohmann::json rest = list[i];
        if (rest.contains("position_m")) {
          d.position_m = Pair(rest["position_m"], item_path + ".position_m");
          rest.erase("position_m");
        }
        if (rest.contains("direction")) {
          const auto& dir = rest["direction"];
          if (!dir.is_string() || (dir != "x" && dir != "y"))
            throw InputError(item_path + ".direction = " + DescribeJson(dir) + ": must be \"x\" or \"y\"");
          d.direction = dir.get<std::string>()[0];
          rest.erase("direction");
        }
        d.damper = ParseDamper(rest, item_path);
        ic.dampers.push_back(d);
      }
    }
    o->Finish({"joint_lever_m", "joint_height_above_cg_m", "coupler", "gangway", "element", "linear_windshield",
               "windshield", "dampers"});
  }
  if (r.Has("track")) {
    const auto& t = r.Raw("track");
    if (!t.is_object()) r.Fail("track", t, "must be an object");
    p.track = t;
  }
  r.Finish({"cars", "car_length_m", "travel_direction", "carbody", "bogie", "wheelset", "contact", "primary", "secondary", "intercar",
            "track"});
  std::string why;
  if (!p.IsValid(&why)) {
    if (path != "vehicle" && why.rfind("vehicle.", 0) == 0) why = path + why.substr(7);
    throw InputError(why);
  }
  return p;
}

nlohmann::json ToJson(const TrainParams& p) {
  nlohmann::json j;
  j["cars"] = p.cars;
  j["car_length_m"] = p.car_length_m;
  j["travel_direction"] = ToString(p.travel);
  j["carbody"] = {{"mass_kg", p.carbody.mass_kg},
                  {"inertia_kg_m2", p.carbody.inertia_kg_m2},
                  {"cg_height_m", p.carbody.cg_height_m},
                  {"floor_height_m", p.carbody.floor_height_m}};
  j["bogie"] = {{"mass_kg", p.bogie.mass_kg},
                {"inertia_kg_m2", p.bogie.inertia_kg_m2},
                {"cg_height_m", p.bogie.cg_height_m},
                {"semi_distance_m", p.bogie.semi_distance_m},
                {"semi_wheelbase_m", p.bogie.semi_wheelbase_m},
                {"motor_extra_mass_kg", p.bogie.motor_extra_mass_kg},
                {"motor_scale_inertia", p.bogie.motor_scale_inertia}};
  j["wheelset"] = {{"mass_kg", p.wheelset.mass_kg},
                   {"inertia_kg_m2", p.wheelset.inertia_kg_m2},
                   {"wheel_radius_m", p.wheelset.wheel_radius_m},
                   {"half_gauge_m", p.wheelset.half_gauge_m}};
  j["contact"] = {{"conicity", p.contact.conicity},         {"f11_N", p.contact.f11_N},
                  {"f22_N", p.contact.f22_N},               {"f23_N_m", p.contact.f23_N_m},
                  {"f33_N_m2", p.contact.f33_N_m2},         {"gravitational_stiffness", p.contact.gravitational_stiffness}};
  const auto& pr = p.primary;
  j["primary"] = {
      {"semi_span_m", pr.semi_span_m},
      {"coil", {{"k_N_per_m", pr.coil.k_N_per_m}, {"height_m", pr.coil.height_m}, {"cz_N_s_per_m", pr.coil.cz_N_s_per_m}}},
      {"node",
       {{"k_N_per_m", pr.node.k_N_per_m},
        {"height_m", pr.node.height_m},
        {"x_from_bogie_centre_m", pr.node.x_from_bogie_centre_m}}},
      {"vertical_damper",
       {{"c_N_s_per_m", pr.vertical_damper.c_N_s_per_m},
        {"series_k_N_per_m", NullableJson(pr.vertical_damper.series_k_N_per_m)},
        {"x_from_bogie_centre_m", pr.vertical_damper.x_from_bogie_centre_m},
        {"height_m", pr.vertical_damper.height_m}}}};
  const auto& s = p.secondary;
  j["secondary"] = {
      {"air_spring",
       {{"semi_span_m", s.air_spring.semi_span_m},
        {"k_N_per_m", s.air_spring.k_N_per_m},
        {"cz_N_s_per_m", s.air_spring.cz_N_s_per_m},
        {"top_height_m", s.air_spring.top_height_m},
        {"bottom_height_m", s.air_spring.bottom_height_m}}},
      {"anti_roll_bar_N_m_per_rad", s.anti_roll_bar_N_m_per_rad},
      {"traction_rod",
       {{"k_N_per_m", s.traction_rod.k_N_per_m},
        {"carbody_height_m", s.traction_rod.carbody_height_m},
        {"bogie_height_m", s.traction_rod.bogie_height_m}}},
      {"lateral_damper",
       {{"count", s.lateral_damper.count},
        {"c_N_s_per_m", s.lateral_damper.c_N_s_per_m},
        {"series_k_N_per_m", NullableJson(s.lateral_damper.series_k_N_per_m)},
        {"carbody_height_m", s.lateral_damper.carbody_height_m},
        {"bogie_height_m", s.lateral_damper.bogie_height_m}}},
      {"yaw_damper",
       {{"c_N_s_per_m", s.yaw_damper.c_N_s_per_m},
        {"series_k_N_per_m", s.yaw_damper.series_k_N_per_m},
        {"semi_span_m", s.yaw_damper.semi_span_m},
        {"height_m", s.yaw_damper.height_m},
        {"law", ToString(s.yaw_damper.law)},
        {"blow_off_velocity_m_per_s", s.yaw_damper.blow_off_velocity_m_per_s},
        {"post_blow_off_c_N_s_per_m", s.yaw_damper.post_blow_off_c_N_s_per_m}}}};
  const auto& ic = p.intercar;
  nlohmann::json positions = nlohmann::json::array();
  for (const auto& q : ic.subunit_positions_m) positions.push_back({q[0], q[1]});
  nlohmann::json dampers = nlohmann::json::array();
  for (const auto& d : ic.dampers) {
    nlohmann::json e = pneushield::ToJson(d.damper);
    e["position_m"] = {d.position_m[0], d.position_m[1]};
    e["direction"] = std::string(1, d.direction);
    dampers.push_back(e);
  }
  j["intercar"] = {
      {"joint_lever_m", NullableJson(ic.joint_lever_m)},
      {"joint_height_above_cg_m", ic.joint_height_above_cg_m},
      {"coupler", {{"kx_N_per_m", ic.coupler.kx_N_per_m}, {"cx_N_s_per_m", ic.coupler.cx_N_s_per_m}}},
      {"gangway", {{"k", ic.gangway.k}, {"c", ic.gangway.c}}},
      {"element", ToString(ic.element)},
      {"linear_windshield",
       {{"K_N_per_m", ic.linear_windshield.K_N_per_m},
        {"C_N_s_per_m", ic.linear_windshield.C_N_s_per_m},
        {"offset_m", ic.linear_windshield.offset_m}}},
      {"windshield",
       {{"subunit_count", ic.windshield.subunit_count},
        {"subunit", pneushield::ToJson(ic.windshield.subunit)},
        {"ambient",
         {{"pressure_Pa", ic.windshield.ambient.pressure_Pa}, {"temperature_K", ic.windshield.ambient.temperature_K}}},
        {"subunit_positions_m", positions}}},
      {"dampers", dampers}};
  j["track"] = p.track;
  return j;
}

}  // namespace pneushield::vehicle
