#include "sos_cpp/map/scan_file.h"

#include <cstring>
#include <fstream>

namespace sos_cpp {
namespace map {

static const char kMagic[8] = {'S', 'O', 'S', 'S', 'C', 'A', 'N', '1'};

bool readScans(const std::string& path, std::vector<Scan>* scans, std::string* message) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    *message = "cannot open scan file '" + path + "'";
    return false;
  }
  char magic[8];
  if (!f.read(magic, 8) || std::memcmp(magic, kMagic, 8) != 0) {
    *message = "'" + path + "' is not a scan file (magic SOSSCAN1 missing)";
    return false;
  }
  scans->clear();
  for (;;) {
    uint32_t n = 0;
    if (!f.read(reinterpret_cast<char*>(&n), 4)) break;
    Scan s;
    float o[3];
    if (!f.read(reinterpret_cast<char*>(o), sizeof o)) {
      *message = "truncated scan header in '" + path + "'";
      return false;
    }
    s.origin = {o[0], o[1], o[2]};
    s.points.resize(n);
    if (n && !f.read(reinterpret_cast<char*>(s.points.data()), static_cast<std::streamsize>(n) * 12)) {
      *message = "truncated scan data in '" + path + "'";
      return false;
    }
    scans->push_back(std::move(s));
  }
  return true;
}

bool writeScans(const std::string& path, const std::vector<Scan>& scans, std::string* message) {
  std::ofstream f(path, std::ios::binary);
  if (!f) {
    *message = "cannot write '" + path + "'";
    return false;
  }
  f.write(kMagic, 8);
  for (const Scan& s : scans) {
    const uint32_t n = static_cast<uint32_t>(s.points.size());
    const float o[3] = {s.origin.x, s.origin.y, s.origin.z};
    f.write(reinterpret_cast<const char*>(&n), 4);
    f.write(reinterpret_cast<const char*>(o), sizeof o);
    f.write(reinterpret_cast<const char*>(s.points.data()), static_cast<std::streamsize>(n) * 12);
  }
  return static_cast<bool>(f);
}

bool writeGrid(const std::string& path, const Grid2D& g, std::string* message) {
  std::ofstream f(path, std::ios::binary);
  if (!f) {
    *message = "cannot write '" + path + "'";
    return false;
  }
  f << "SOSGRID1 " << g.width << " " << g.height << " " << g.origin_x << " " << g.origin_y << " "
    << g.resolution << "\n";
  f.write(reinterpret_cast<const char*>(g.data.data()), static_cast<std::streamsize>(g.data.size()));
  return static_cast<bool>(f);
}

}  // namespace map
}  // namespace sos_cpp
