// ROS-free command-line front end of sos_map for benchmarks, offline use and the lockstep
// missions (sos_py mission/mapport.py): the octomap_mapper node's parameters and insertion path.
//   octomap_mapper_tool batch SCANS [options]   insert a scan file (map frame), print JSON figures
//   octomap_mapper_tool serve [options]         one map, requests on stdin (below)
// options: --params FILE (default: the sos_cpp package's config/octomap_mapper.yaml), then
//          --resolution R --max-range M --floor-max-z Z --hit P --miss P --bounds X0 Y0 X1 Y1
//          --stride N --min-translation M --min-rotation RAD --grid OUT --bt OUT
// serve requests, one text line each; a binary payload follows where said:
//   wants B00 .. B23                 would a cloud with the base at this pose (3 x 4, row-major)
//                                    be inserted?  -> {"wants": true|false}
//   insert W H gate|force S00 .. S23 [B00 .. B23]   + W*H float32 x y z (sensor frame, NaN = no
//                                    return): the node's insert (gate, stride, transform, footprint
//                                    around the base; no base: no footprint, force: no gate)
//   scan N OX OY OZ                  + N float32 x y z in the map frame: a raw OctoMap insert
//   free X Y R                       unknown cells within R of (X, Y) are free
//   grid                             the projection
// Every request but `wants` is answered with a JSON line, then "SOSGRID1 w h ox oy res\n" and
// w*h int8 cells. A bad request gets {"error": ...} (and no grid); `quit` or EOF ends.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "sos_cpp/map/mapper.h"
#include "sos_cpp/map/scan_file.h"
#include "sos_cpp/yaml_params.h"

using namespace sos_cpp::map;

namespace {

struct Options {
  MapperParams params;
  std::string params_file, grid_out, bt_out, scans;
};

int usage() {
  std::cerr << "usage: octomap_mapper_tool batch SCANS|serve [--params FILE] [--resolution R]\n"
               "       [--max-range M] [--floor-max-z Z] [--hit P] [--miss P] [--bounds X0 Y0 X1 Y1]\n"
               "       [--stride N] [--min-translation M] [--min-rotation RAD] [--grid OUT] [--bt OUT]\n";
  return 2;
}

double number(const std::string& s) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || !end || *end != '\0') throw std::runtime_error("not a number: " + s);
  return v;
}

// The parameter file first, then the command line's overrides.
void parse(int argc, char** argv, int start, Options* o) {
  for (int i = start; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == "--params") o->params_file = argv[i + 1];
  }
  if (o->params_file.empty()) o->params_file = sos::packageConfig("sos_cpp", "octomap_mapper.yaml");
  o->params = readMapperParams(sos::YamlParams(o->params_file));
  MapperParams& p = o->params;
  for (int i = start; i < argc; ++i) {
    const std::string a = argv[i];
    auto need = [&](int n) {
      if (i + n >= argc) throw std::runtime_error(a + " needs " + std::to_string(n) + " value(s)");
    };
    auto num = [&](int k) { return number(argv[i + k]); };
    if (a == "--params") { need(1); i += 1; }
    else if (a == "--resolution") { need(1); p.map.resolution = num(1); i += 1; }
    else if (a == "--max-range") { need(1); p.map.max_range = num(1); i += 1; }
    else if (a == "--floor-max-z") { need(1); p.map.floor_max_z = num(1); i += 1; }
    else if (a == "--hit") { need(1); p.map.prob_hit = num(1); i += 1; }
    else if (a == "--miss") { need(1); p.map.prob_miss = num(1); i += 1; }
    else if (a == "--stride") { need(1); p.point_stride = static_cast<int>(num(1)); i += 1; }
    else if (a == "--min-translation") { need(1); p.min_translation = num(1); i += 1; }
    else if (a == "--min-rotation") { need(1); p.min_rotation = num(1); i += 1; }
    else if (a == "--bounds") { need(4); for (int k = 0; k < 4; ++k) p.bounds[k] = num(k + 1); i += 4; }
    else if (a == "--grid") { need(1); o->grid_out = argv[i + 1]; i += 1; }
    else if (a == "--bt") { need(1); o->bt_out = argv[i + 1]; i += 1; }
    else throw std::runtime_error("unknown option " + a);
  }
  const std::string err = validate(p.map);
  if (!err.empty()) throw std::runtime_error("map parameters: " + err);
}

double msSince(std::chrono::steady_clock::time_point t0) {
  return 1000.0 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int batch(const Options& o) {
  std::vector<Scan> scans;
  std::string msg;
  if (!readScans(o.scans, &scans, &msg)) {
    std::cerr << "octomap_mapper_tool: " << msg << "\n";
    return 1;
  }
  Mapper m(o.params);
  size_t points = 0, invalid = 0;
  double insert_ms = 0, max_insert_ms = 0;
  for (const Scan& s : scans) {
    auto t0 = std::chrono::steady_clock::now();
    InsertStats st = m.octomap().insert(s.points, s.origin);
    const double dt = msSince(t0);
    insert_ms += dt;
    max_insert_ms = std::max(max_insert_ms, dt);
    points += st.points_in - st.points_invalid;
    invalid += st.points_invalid;
  }
  auto t0 = std::chrono::steady_clock::now();
  Grid2D g = m.grid();
  const double project_ms = msSince(t0);
  if (!o.grid_out.empty() && !writeGrid(o.grid_out, g, &msg)) {
    std::cerr << "octomap_mapper_tool: " << msg << "\n";
    return 1;
  }
  if (!o.bt_out.empty() && !m.octomap().save(o.bt_out, &msg)) {
    std::cerr << "octomap_mapper_tool: " << msg << "\n";
    return 1;
  }
  const size_t n = scans.size();
  std::printf(
      "{\"scans\": %zu, \"points\": %zu, \"invalid_points\": %zu, \"insert_s\": %.6f, "
      "\"points_per_s\": %.1f, \"mean_insert_ms\": %.3f, \"max_insert_ms\": %.3f, "
      "\"project_ms\": %.3f, \"memory_bytes\": %zu, \"leaves\": %zu, \"grid\": [%d, %d]}\n",
      n, points, invalid, insert_ms / 1000, insert_ms > 0 ? points / (insert_ms / 1000) : 0.0,
      n ? insert_ms / n : 0.0, max_insert_ms, project_ms, m.octomap().memoryBytes(),
      m.octomap().leafCount(), g.width, g.height);
  return 0;
}

// 12 numbers of a 3 x 4 row-major pose from `in`.
Eigen::Isometry3d pose(std::istream& in) {
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c)
      if (!(in >> t(r, c)) || !std::isfinite(t(r, c))) throw std::runtime_error("a pose needs 12 finite numbers");
  return Eigen::Isometry3d(t);
}

std::vector<Point3> payload(size_t n) {
  std::vector<Point3> pts(n);
  if (n && std::fread(pts.data(), 12, n, stdin) != n) throw std::runtime_error("truncated points on stdin");
  return pts;
}

void sendGrid(const Mapper& m, const std::string& json) {
  auto t0 = std::chrono::steady_clock::now();
  const Grid2D g = m.grid();
  std::printf("%s, \"project_ms\": %.3f, \"clouds\": %zu, \"memory_bytes\": %zu}\n", json.c_str(),
              msSince(t0), m.clouds(), m.octomap().memoryBytes());
  std::printf("SOSGRID1 %d %d %.9g %.9g %.9g\n", g.width, g.height, g.origin_x, g.origin_y, g.resolution);
  std::fwrite(g.data.data(), 1, g.data.size(), stdout);
}

// One request; false at its end. Throws std::runtime_error for a bad request.
bool answer(Mapper& m, const std::string& line) {
  std::istringstream in(line);
  std::string cmd;
  in >> cmd;
  char buf[256];
  if (cmd == "quit" || cmd.empty()) return false;
  if (cmd == "wants") {
    std::printf("{\"wants\": %s}\n", m.wants(pose(in)) ? "true" : "false");
  } else if (cmd == "insert") {
    size_t w = 0, h = 0;
    std::string mode;
    if (!(in >> w >> h >> mode) || (mode != "gate" && mode != "force")) {
      throw std::runtime_error("insert needs W H gate|force, then the poses");
    }
    const std::vector<Point3> pts = payload(w * h);  // read first: the stream stays in step
    const Eigen::Isometry3d sensor = pose(in);
    const bool has_base = static_cast<bool>(in >> std::ws) && in.peek() != EOF;
    const Eigen::Isometry3d base = has_base ? pose(in) : sensor;
    auto t0 = std::chrono::steady_clock::now();
    const MapperInsert r = m.insert(pts, w, h, sensor, has_base ? &base : nullptr, mode == "force");
    std::snprintf(buf, sizeof buf, "{\"inserted\": %s, \"points\": %zu, \"invalid_points\": %zu, "
                  "\"insert_ms\": %.3f", r.inserted ? "true" : "false", r.points,
                  r.stats.points_invalid, msSince(t0));
    sendGrid(m, buf);
  } else if (cmd == "scan") {
    size_t n = 0;
    float o[3];
    if (!(in >> n >> o[0] >> o[1] >> o[2])) throw std::runtime_error("scan needs N OX OY OZ");
    const std::vector<Point3> pts = payload(n);
    auto t0 = std::chrono::steady_clock::now();
    const InsertStats st = m.octomap().insert(pts, {o[0], o[1], o[2]});
    std::snprintf(buf, sizeof buf, "{\"points\": %zu, \"invalid_points\": %zu, \"insert_ms\": %.3f",
                  st.points_in - st.points_invalid, st.points_invalid, msSince(t0));
    sendGrid(m, buf);
  } else if (cmd == "free") {
    double x, y, r;
    if (!(in >> x >> y >> r)) throw std::runtime_error("free needs X Y R");
    m.markFree(x, y, r);
    sendGrid(m, "{\"free\": true");
  } else if (cmd == "grid") {
    sendGrid(m, "{\"grid\": true");
  } else {
    throw std::runtime_error("unknown request '" + cmd + "'");
  }
  return true;
}

int serve(const Options& o) {
  Mapper m(o.params);
  char line[4096];
  while (std::fgets(line, sizeof line, stdin)) {
    std::string text(line);
    if (!text.empty() && text.back() == '\n') text.pop_back();
    try {
      if (!answer(m, text)) break;
    } catch (const std::exception& e) {
      std::string why = e.what();
      for (char& c : why) c = c == '"' ? '\'' : c;
      std::printf("{\"error\": \"%s\"}\n", why.c_str());
      if (why.find("truncated") != std::string::npos) return 1;  // the stream is out of step
    }
    std::fflush(stdout);
  }
  std::string msg;
  if (!o.bt_out.empty() && !m.octomap().save(o.bt_out, &msg)) {
    std::cerr << "octomap_mapper_tool: " << msg << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage();
  const std::string mode = argv[1];
  Options o;
  try {
    int start = 2;
    if (mode == "batch") {
      if (argc < 3) return usage();
      o.scans = argv[2];
      start = 3;
    } else if (mode != "serve") {
      return usage();
    }
    parse(argc, argv, start, &o);
    return mode == "batch" ? batch(o) : serve(o);
  } catch (const std::exception& e) {
    std::cerr << "octomap_mapper_tool: " << e.what() << "\n";
    return 2;
  }
}
