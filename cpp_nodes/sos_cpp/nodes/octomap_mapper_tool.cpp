// ROS-free command-line front end of sos_map for benchmarks and offline use.
//   octomap_mapper_tool batch SCANS [options]   insert a scan file, print JSON figures
//   octomap_mapper_tool serve [options]         read scans on stdin, answer each with a JSON
//                                               line followed by the projected grid
// options: --resolution R --max-range M --floor-max-z Z --hit P --miss P
//          --bounds X0 Y0 X1 Y1 --grid OUT --bt OUT
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "sos_cpp/map/octo_map.h"
#include "sos_cpp/map/scan_file.h"

using sos_cpp::map::Grid2D;
using sos_cpp::map::InsertStats;
using sos_cpp::map::MapParams;
using sos_cpp::map::OctoMap;
using sos_cpp::map::Scan;

namespace {

struct Options {
  MapParams params;
  double bounds[4] = {0, 0, 0, 0};
  std::string grid_out, bt_out, scans;
};

int usage() {
  std::cerr << "usage: octomap_mapper_tool batch SCANS|serve [--resolution R] [--max-range M]\n"
               "       [--floor-max-z Z] [--hit P] [--miss P] [--bounds X0 Y0 X1 Y1]\n"
               "       [--grid OUT] [--bt OUT]\n";
  return 2;
}

bool number(const char* s, double* v) {
  char* end = nullptr;
  *v = std::strtod(s, &end);
  return end && *end == '\0' && end != s;
}

bool parse(int argc, char** argv, int start, Options* o) {
  for (int i = start; i < argc; ++i) {
    const std::string a = argv[i];
    auto need = [&](int n) {
      if (i + n >= argc) throw std::runtime_error(a + " needs " + std::to_string(n) + " value(s)");
    };
    auto num = [&](int k) {
      double v;
      if (!number(argv[i + k], &v)) throw std::runtime_error(a + ": not a number: " + argv[i + k]);
      return v;
    };
    if (a == "--resolution") { need(1); o->params.resolution = num(1); i += 1; }
    else if (a == "--max-range") { need(1); o->params.max_range = num(1); i += 1; }
    else if (a == "--floor-max-z") { need(1); o->params.floor_max_z = num(1); i += 1; }
    else if (a == "--hit") { need(1); o->params.prob_hit = num(1); i += 1; }
    else if (a == "--miss") { need(1); o->params.prob_miss = num(1); i += 1; }
    else if (a == "--bounds") { need(4); for (int k = 0; k < 4; ++k) o->bounds[k] = num(k + 1); i += 4; }
    else if (a == "--grid") { need(1); o->grid_out = argv[i + 1]; i += 1; }
    else if (a == "--bt") { need(1); o->bt_out = argv[i + 1]; i += 1; }
    else throw std::runtime_error("unknown option " + a);
  }
  return true;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Grid2D project(const OctoMap& m, const Options& o) {
  return m.project(o.bounds[0], o.bounds[1], o.bounds[2], o.bounds[3]);
}

int batch(const Options& o) {
  std::vector<Scan> scans;
  std::string msg;
  if (!sos_cpp::map::readScans(o.scans, &scans, &msg)) {
    std::cerr << "octomap_mapper_tool: " << msg << "\n";
    return 1;
  }
  OctoMap m(o.params);
  size_t points = 0, invalid = 0;
  double insert_s = 0, max_insert_s = 0, project_s = 0;
  for (const Scan& s : scans) {
    auto t0 = std::chrono::steady_clock::now();
    InsertStats st = m.insert(s.points, s.origin);
    const double dt = seconds_since(t0);
    insert_s += dt;
    max_insert_s = std::max(max_insert_s, dt);
    points += st.points_in - st.points_invalid;
    invalid += st.points_invalid;
  }
  auto t0 = std::chrono::steady_clock::now();
  Grid2D g = project(m, o);
  project_s = seconds_since(t0);
  if (!o.grid_out.empty() && !sos_cpp::map::writeGrid(o.grid_out, g, &msg)) {
    std::cerr << "octomap_mapper_tool: " << msg << "\n";
    return 1;
  }
  if (!o.bt_out.empty() && !m.save(o.bt_out, &msg)) {
    std::cerr << "octomap_mapper_tool: " << msg << "\n";
    return 1;
  }
  const size_t n = scans.size();
  std::printf(
      "{\"scans\": %zu, \"points\": %zu, \"invalid_points\": %zu, \"insert_s\": %.6f, "
      "\"points_per_s\": %.1f, \"mean_insert_ms\": %.3f, \"max_insert_ms\": %.3f, "
      "\"project_ms\": %.3f, \"memory_bytes\": %zu, \"leaves\": %zu, \"grid\": [%d, %d]}\n",
      n, points, invalid, insert_s, insert_s > 0 ? points / insert_s : 0.0,
      n ? 1000 * insert_s / n : 0.0, 1000 * max_insert_s, 1000 * project_s, m.memoryBytes(),
      m.leafCount(), g.width, g.height);
  return 0;
}

// One scan per request (uint32 n, float32 origin[3], float32 xyz[3n]); n = 0xffffffff ends.
int serve(const Options& o) {
  OctoMap m(o.params);
  std::vector<sos_cpp::map::Point3> pts;
  for (;;) {
    uint32_t n = 0;
    float origin[3];
    if (std::fread(&n, 4, 1, stdin) != 1 || n == 0xffffffffu) break;
    if (std::fread(origin, 4, 3, stdin) != 3) break;
    pts.resize(n);
    if (n && std::fread(pts.data(), 12, n, stdin) != n) {
      std::cerr << "octomap_mapper_tool: truncated scan on stdin\n";
      return 1;
    }
    auto t0 = std::chrono::steady_clock::now();
    InsertStats st = m.insert(pts, {origin[0], origin[1], origin[2]});
    const double ins = seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    Grid2D g = project(m, o);
    const double prj = seconds_since(t0);
    std::printf("{\"points\": %zu, \"invalid_points\": %zu, \"insert_ms\": %.3f, \"project_ms\": %.3f, "
                "\"memory_bytes\": %zu}\n",
                st.points_in - st.points_invalid, st.points_invalid, 1000 * ins, 1000 * prj,
                m.memoryBytes());
    std::printf("SOSGRID1 %d %d %.9g %.9g %.9g\n", g.width, g.height, g.origin_x, g.origin_y,
                g.resolution);
    std::fwrite(g.data.data(), 1, g.data.size(), stdout);
    std::fflush(stdout);
  }
  std::string msg;
  if (!o.bt_out.empty() && !m.save(o.bt_out, &msg)) {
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
