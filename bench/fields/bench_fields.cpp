// Write/read throughput of field files. Prints one JSON line per case:
// {"bench":"fields_io","case":...,"cells":...,"fields":...,"bytes":...,"write_s":...,"read_s":...}
// Usage: bench_fields [output_dir] (default: the system temporary directory).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "gw/fields/field_set.hpp"

namespace {

using Clock = std::chrono::steady_clock;

gw::fields::FieldSet make_set(std::size_t nx, std::size_t nz, int nfields) {
  gw::fields::FieldSet fs;
  fs.grid = nx > 1 ? gw::fields::Grid::uniform_2d(0, 1, nx, 0, 1, nz)
                   : gw::fields::Grid::uniform_1d(0, 1, nz);
  const std::size_t n = fs.grid.size();
  for (int k = 0; k < nfields; ++k) {
    gw::fields::Field f;
    f.name = "field_" + std::to_string(k);
    f.units = "1";
    f.value.resize(n);
    f.error.resize(n);
    f.count.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      f.value[i] = std::sin(0.001 * static_cast<double>(i * static_cast<std::size_t>(k + 1)));
      f.error[i] = 0.01;
      f.count[i] = static_cast<std::int64_t>(i);
    }
    fs.add(std::move(f));
  }
  return fs;
}

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

void run(const std::string& name, std::size_t nx, std::size_t nz, int nfields, int repeats,
         const std::filesystem::path& dir) {
  const gw::fields::FieldSet fs = make_set(nx, nz, nfields);
  const std::string path = (dir / ("bench_fields_" + name + ".h5")).string();
  double write_s = 1e300, read_s = 1e300;  // best of `repeats`: least disturbed by other load
  std::size_t checksum = 0;
  for (int r = 0; r < repeats; ++r) {
    auto t0 = Clock::now();
    gw::fields::write(fs, path);
    write_s = std::min(write_s, seconds_since(t0));
    t0 = Clock::now();
    const gw::fields::FieldSet back = gw::fields::read(path);
    read_s = std::min(read_s, seconds_since(t0));
    checksum += back.fields.size();
  }
  const auto bytes = std::filesystem::file_size(path);
  std::printf(
      "{\"bench\":\"fields_io\",\"case\":\"%s\",\"cells\":%zu,\"fields\":%d,\"bytes\":%ju,"
      "\"write_s\":%.6f,\"read_s\":%.6f,\"write_MBps\":%.1f,\"read_MBps\":%.1f,\"check\":%zu}\n",
      name.c_str(), fs.grid.size(), nfields, static_cast<std::uintmax_t>(bytes), write_s, read_s,
      static_cast<double>(bytes) / write_s / 1e6, static_cast<double>(bytes) / read_s / 1e6,
      checksum);
  std::filesystem::remove(path);
  std::filesystem::remove(gw::fields::xdmf_path_for(path));
}

}  // namespace

int main(int argc, char** argv) {
  const std::filesystem::path dir = argc > 1 ? argv[1] : std::filesystem::temp_directory_path();
  run("profile_1d", 1, 200, 12, 20, dir);
  run("map_2d_small", 64, 64, 12, 10, dir);
  run("map_2d_large", 512, 512, 12, 3, dir);
  return 0;
}
