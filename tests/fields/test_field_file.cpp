// Field files on disk: exact round trips, the layout seen through the HDF5 C API and h5ls
// (independently of our reader), every refusal of read(), atomicity and the XDMF sidecar.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <regex>
#include <sstream>

#include "gw/common/atomic_file.hpp"
#include "gw/common/error.hpp"
#include "gw/fields/field_set.hpp"

namespace gw::fields {
namespace {

namespace fsys = std::filesystem;

// ------------------------------------------------------------------------------- fixtures

class FieldFile : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fsys::temp_directory_path() /
           ("gw_fields_" + std::to_string(::getpid()) + "_" + info->name());
    fsys::remove_all(dir_);
    fsys::create_directories(dir_);
  }
  void TearDown() override { fsys::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fsys::path dir_;
};

Provenance sample_provenance() {
  Provenance p;
  p.source = "particles";
  p.case_name = "leidenfrost";
  p.case_toml = "[system]\ndimension = 2\nname = \"bed \\u00e9\" # UTF-8: é σ √\n";
  p.seed = 18446744073709551557ull;  // above INT64_MAX: must survive as unsigned
  p.program = "gw-particles";
  p.version = "0.1.0";
  p.git_commit = "abc123-dirty";
  p.created = "2026-12-13T04:00:00Z";
  p.command_line = "gw-particles --case leidenfrost --set 'a=b c'";
  return p;
}

// Values chosen to expose any lossy conversion: NaN, infinities, -0, subnormals, 0.1.
std::vector<double> tricky_values(std::size_t n, double scale) {
  const double special[] = {std::numeric_limits<double>::quiet_NaN(),
                            std::numeric_limits<double>::infinity(), -0.0,
                            std::numeric_limits<double>::denorm_min(), 0.1, -1e300};
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) {
    v[i] = i < std::size(special) ? special[i] : scale * std::sin(static_cast<double>(i) + 0.25);
  }
  return v;
}

FieldSet sample_set(bool two_d) {
  FieldSet fs;
  fs.grid = two_d ? Grid::uniform_2d(-2.0, 2.0, 4, 0.0, 7.0, 7) : Grid::uniform_1d(0.0, 1.0, 10);
  if (!two_d) fs.grid.z_edges[3] = 0.31;  // non-uniform edges survive too
  fs.provenance = sample_provenance();
  const std::size_t n = fs.grid.size();
  // Names deliberately not in alphabetical order: file order must be preserved.
  Field phi{names::packing_fraction, "1", "area fraction", false, tricky_values(n, 0.4),
            std::vector<double>(n, 0.01), std::vector<std::int64_t>(n, 0)};
  for (std::size_t i = 0; i < n; ++i) phi.count[i] = static_cast<std::int64_t>(i) * 1000003;
  phi.count[0] = std::numeric_limits<std::int64_t>::max();
  fs.add(phi);
  fs.add(Field{names::temperature, "m g d", "granular temperature", false, tricky_values(n, 3.0),
               std::vector<double>(n, 0.25), {}});
  fs.add(Field{names::mach_number, "1", "|u|/c", true, tricky_values(n, 0.01), {}, {}});
  Field counts_only{"collisions", "1", "collision count per cell", false,
                    std::vector<double>(n, 2.5), {}, std::vector<std::int64_t>(n, 42)};
  fs.add(counts_only);
  fs.metadata["kernel"] = std::string("gaussian");
  fs.metadata["width"] = 0.75;
  fs.metadata["blocks"] = std::int64_t{-9007199254740993};  // not representable as double
  fs.metadata["window"] = std::vector<double>{100.0, 200.5};
  fs.metadata["empty_array"] = std::vector<double>{};
  fs.metadata["empty_string"] = std::string();
  fs.metadata["unicode"] = std::string("\xcf\x83 / \xe2\x88\x9a" "2");  // "σ / √2"
  std::vector<double> big(20000);  // 160 kB: beyond HDF5's 64 kB compact-attribute limit
  for (std::size_t i = 0; i < big.size(); ++i) big[i] = 1.0 / static_cast<double>(i + 1);
  fs.metadata["big_array"] = big;
  return fs;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

void expect_identical(const FieldSet& a, const FieldSet& b) {
  EXPECT_EQ(a.grid, b.grid);
  EXPECT_EQ(a.provenance.source, b.provenance.source);
  EXPECT_EQ(a.provenance.case_name, b.provenance.case_name);
  EXPECT_EQ(a.provenance.case_toml, b.provenance.case_toml);
  EXPECT_EQ(a.provenance.seed, b.provenance.seed);
  EXPECT_EQ(a.provenance.program, b.provenance.program);
  EXPECT_EQ(a.provenance.version, b.provenance.version);
  EXPECT_EQ(a.provenance.git_commit, b.provenance.git_commit);
  EXPECT_EQ(a.provenance.created, b.provenance.created);
  EXPECT_EQ(a.provenance.command_line, b.provenance.command_line);
  EXPECT_EQ(a.metadata, b.metadata);
  ASSERT_EQ(a.fields.size(), b.fields.size());
  for (std::size_t i = 0; i < a.fields.size(); ++i) {
    const Field& fa = a.fields[i];
    const Field& fb = b.fields[i];
    SCOPED_TRACE(fa.name);
    EXPECT_EQ(fa.name, fb.name);
    EXPECT_EQ(fa.units, fb.units);
    EXPECT_EQ(fa.description, fb.description);
    EXPECT_EQ(fa.derived, fb.derived);
    EXPECT_TRUE(same_bits(fa.value, fb.value));  // bitwise: NaN and -0 included
    EXPECT_TRUE(same_bits(fa.error, fb.error));
    EXPECT_EQ(fa.count, fb.count);
  }
}

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string read_error(const std::string& p) {
  ::testing::internal::CaptureStderr();
  std::string msg = "<no error>";
  try {
    (void)read(p);
  } catch (const gw::Error& e) {
    msg = e.what();
  }
  const std::string printed = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(printed, "") << "read() must not print HDF5's error stack";
  EXPECT_NE(msg.find(p), std::string::npos) << "message must name the file: " << msg;
  return msg;
}

// --- independent HDF5 C-API access (no gw_fields code) --------------------------------

struct H5Id {
  hid_t id;
  herr_t (*close)(hid_t);
  ~H5Id() {
    if (id >= 0) close(id);
  }
};

std::string string_attr(hid_t obj, const char* name) {
  H5Id a{H5Aopen(obj, name, H5P_DEFAULT), H5Aclose};
  EXPECT_GE(a.id, 0) << name;
  H5Id t{H5Aget_type(a.id), H5Tclose};
  EXPECT_EQ(H5Tget_class(t.id), H5T_STRING) << name;
  EXPECT_GT(H5Tis_variable_str(t.id), 0) << name << ": documented as variable-length";
  EXPECT_EQ(H5Tget_cset(t.id), H5T_CSET_UTF8) << name << ": documented as UTF-8";
  char* s = nullptr;
  EXPECT_GE(H5Aread(a.id, t.id, &s), 0);
  std::string out = s ? s : "";
  H5free_memory(s);
  return out;
}

std::vector<long long> int_attr(hid_t obj, const char* name, H5T_class_t* cls = nullptr) {
  H5Id a{H5Aopen(obj, name, H5P_DEFAULT), H5Aclose};
  EXPECT_GE(a.id, 0) << name;
  H5Id t{H5Aget_type(a.id), H5Tclose};
  if (cls) *cls = H5Tget_class(t.id);
  EXPECT_EQ(H5Tget_class(t.id), H5T_INTEGER) << name;
  H5Id s{H5Aget_space(a.id), H5Sclose};
  std::vector<long long> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(s.id)));
  EXPECT_GE(H5Aread(a.id, H5T_NATIVE_LLONG, v.data()), 0);
  return v;
}

std::vector<hsize_t> dataset_dims(hid_t loc, const std::string& name, H5T_class_t cls,
                                  std::size_t type_size) {
  H5Id d{H5Dopen2(loc, name.c_str(), H5P_DEFAULT), H5Dclose};
  EXPECT_GE(d.id, 0) << name;
  if (d.id < 0) return {};
  H5Id t{H5Dget_type(d.id), H5Tclose};
  EXPECT_EQ(H5Tget_class(t.id), cls) << name;
  EXPECT_EQ(H5Tget_size(t.id), type_size) << name;
  H5Id s{H5Dget_space(d.id), H5Sclose};
  std::vector<hsize_t> dims(static_cast<std::size_t>(H5Sget_simple_extent_ndims(s.id)));
  H5Sget_simple_extent_dims(s.id, dims.data(), nullptr);
  return dims;
}

std::vector<double> dataset_values(hid_t loc, const std::string& name) {
  H5Id d{H5Dopen2(loc, name.c_str(), H5P_DEFAULT), H5Dclose};
  H5Id s{H5Dget_space(d.id), H5Sclose};
  std::vector<double> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(s.id)));
  EXPECT_GE(H5Dread(d.id, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), 0);
  return v;
}

bool exists(hid_t file, const std::string& path) {
  // Checks each component: H5Lexists on a nested path requires its parents to exist.
  std::string partial;
  std::stringstream ss(path);
  std::string part;
  while (std::getline(ss, part, '/')) {
    if (part.empty()) continue;
    partial += "/" + part;
    if (H5Lexists(file, partial.c_str(), H5P_DEFAULT) <= 0) return false;
  }
  return true;
}

// Replaces (or creates) a float dataset in an existing file: for corrupting good files.
void replace_dataset(const std::string& file, const std::string& name,
                     const std::vector<double>& data, const std::vector<hsize_t>& dims) {
  H5Id f{H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose};
  ASSERT_GE(f.id, 0);
  if (exists(f.id, name)) {
    ASSERT_GE(H5Ldelete(f.id, name.c_str(), H5P_DEFAULT), 0);
  }
  H5Id s{H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose};
  H5Id d{H5Dcreate2(f.id, name.c_str(), H5T_IEEE_F64LE, s.id, H5P_DEFAULT, H5P_DEFAULT,
                    H5P_DEFAULT),
         H5Dclose};
  ASSERT_GE(d.id, 0);
  ASSERT_GE(H5Dwrite(d.id, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), 0);
}

std::vector<std::string> files_in(const fsys::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fsys::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

// ------------------------------------------------------------------------------- round trip

TEST_F(FieldFile, RoundTrip1dIsExact) {
  const FieldSet fs = sample_set(false);
  write(fs, path("profile.h5"));
  expect_identical(fs, read(path("profile.h5")));
}

TEST_F(FieldFile, RoundTrip2dIsExact) {
  const FieldSet fs = sample_set(true);
  write(fs, path("map.h5"));
  expect_identical(fs, read(path("map.h5")));
}

TEST_F(FieldFile, RoundTripMinimalSet) {
  // No fields, no metadata, default provenance: still a valid file.
  FieldSet fs;
  fs.grid = Grid::uniform_1d(0.0, 1.0, 1);
  write(fs, path("empty.h5"));
  const FieldSet back = read(path("empty.h5"));
  expect_identical(fs, back);
  EXPECT_TRUE(back.fields.empty());
  EXPECT_TRUE(back.metadata.empty());
}

TEST_F(FieldFile, OverwritesAnExistingFile) {
  write(sample_set(true), path("f.h5"));
  const FieldSet one_d = sample_set(false);
  write(one_d, path("f.h5"));
  expect_identical(one_d, read(path("f.h5")));
  EXPECT_EQ(files_in(dir_), (std::vector<std::string>{"f.h5", "f.xmf"}));
}

// ------------------------------------------------------------------------------- layout

TEST_F(FieldFile, LayoutThroughTheCApi) {
  const FieldSet fs = sample_set(true);
  const std::string p = path("map.h5");
  write(fs, p);
  H5Id f{H5Fopen(p.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
  ASSERT_GE(f.id, 0);

  EXPECT_EQ(string_attr(f.id, "format"), "gw-fields");
  EXPECT_EQ(int_attr(f.id, "format_version"), std::vector<long long>{1});

  H5Id h5md{H5Gopen2(f.id, "/h5md", H5P_DEFAULT), H5Gclose};
  ASSERT_GE(h5md.id, 0);
  EXPECT_EQ(int_attr(h5md.id, "version"), (std::vector<long long>{1, 1}));
  H5Id author{H5Gopen2(f.id, "/h5md/author", H5P_DEFAULT), H5Gclose};
  EXPECT_FALSE(string_attr(author.id, "name").empty());
  H5Id creator{H5Gopen2(f.id, "/h5md/creator", H5P_DEFAULT), H5Gclose};
  EXPECT_EQ(string_attr(creator.id, "name"), "granular-workbench");
  EXPECT_EQ(string_attr(creator.id, "version"), "0.1.0");

  H5Id prov{H5Gopen2(f.id, "/provenance", H5P_DEFAULT), H5Gclose};
  ASSERT_GE(prov.id, 0);
  EXPECT_EQ(string_attr(prov.id, "source"), "particles");
  EXPECT_EQ(string_attr(prov.id, "case_name"), "leidenfrost");
  EXPECT_EQ(string_attr(prov.id, "case_toml"), fs.provenance.case_toml);
  EXPECT_EQ(string_attr(prov.id, "program"), "gw-particles");
  EXPECT_EQ(string_attr(prov.id, "version"), "0.1.0");
  EXPECT_EQ(string_attr(prov.id, "git_commit"), "abc123-dirty");
  EXPECT_EQ(string_attr(prov.id, "created"), "2026-12-13T04:00:00Z");
  EXPECT_EQ(string_attr(prov.id, "command_line"), fs.provenance.command_line);
  {
    H5Id a{H5Aopen(prov.id, "seed", H5P_DEFAULT), H5Aclose};
    H5Id t{H5Aget_type(a.id), H5Tclose};
    EXPECT_EQ(H5Tget_class(t.id), H5T_INTEGER);
    EXPECT_EQ(H5Tget_sign(t.id), H5T_SGN_NONE);
    EXPECT_EQ(H5Tget_size(t.id), 8u);
    unsigned long long seed = 0;
    H5Aread(a.id, H5T_NATIVE_ULLONG, &seed);
    EXPECT_EQ(seed, fs.provenance.seed);
  }
  H5Id params{H5Gopen2(f.id, "/parameters", H5P_DEFAULT), H5Gclose};
  ASSERT_GE(params.id, 0);
  EXPECT_EQ(string_attr(params.id, "case"), fs.provenance.case_toml);
  EXPECT_GT(H5Aexists(params.id, "seed"), 0);

  H5Id grid{H5Gopen2(f.id, "/grid", H5P_DEFAULT), H5Gclose};
  ASSERT_GE(grid.id, 0);
  EXPECT_EQ(int_attr(grid.id, "dimension"), std::vector<long long>{2});
  EXPECT_EQ(dataset_dims(grid.id, "z_edges", H5T_FLOAT, 8), std::vector<hsize_t>{8});
  EXPECT_EQ(dataset_dims(grid.id, "z_centres", H5T_FLOAT, 8), std::vector<hsize_t>{7});
  EXPECT_EQ(dataset_dims(grid.id, "x_edges", H5T_FLOAT, 8), std::vector<hsize_t>{5});
  EXPECT_EQ(dataset_dims(grid.id, "x_centres", H5T_FLOAT, 8), std::vector<hsize_t>{4});
  EXPECT_EQ(dataset_values(grid.id, "x_centres"), fs.grid.x_centres());
  EXPECT_EQ(dataset_values(grid.id, "z_edges"), fs.grid.z_edges);

  const std::vector<hsize_t> shape{7, 4};  // [nz, nx]
  for (const Field& field : fs.fields) {
    SCOPED_TRACE(field.name);
    const std::string g = "/fields/" + field.name;
    H5Id fg{H5Gopen2(f.id, g.c_str(), H5P_DEFAULT), H5Gclose};
    ASSERT_GE(fg.id, 0);
    EXPECT_EQ(string_attr(fg.id, "units"), field.units);
    EXPECT_EQ(string_attr(fg.id, "description"), field.description);
    EXPECT_EQ(int_attr(fg.id, "derived"), std::vector<long long>{field.derived ? 1 : 0});
    EXPECT_EQ(dataset_dims(fg.id, "value", H5T_FLOAT, 8), shape);
    // Row-major [nz, nx] equals the in-memory z-major order index = iz * nx + ix.
    EXPECT_TRUE(same_bits(dataset_values(fg.id, "value"), field.value));
    EXPECT_EQ(exists(f.id, g + "/error"), !field.error.empty());
    EXPECT_EQ(exists(f.id, g + "/count"), !field.count.empty());
    if (!field.error.empty()) {
      EXPECT_EQ(dataset_dims(fg.id, "error", H5T_FLOAT, 8), shape);
    }
    if (!field.count.empty()) {
      EXPECT_EQ(dataset_dims(fg.id, "count", H5T_INTEGER, 8), shape);
    }
  }

  H5Id md{H5Gopen2(f.id, "/metadata", H5P_DEFAULT), H5Gclose};
  ASSERT_GE(md.id, 0);
  H5O_info_t info;
  ASSERT_GE(H5Oget_info(md.id, &info), 0);
  EXPECT_EQ(info.num_attrs, fs.metadata.size());
  EXPECT_EQ(string_attr(md.id, "kernel"), "gaussian");
  EXPECT_EQ(int_attr(md.id, "blocks"), std::vector<long long>{-9007199254740993});
  {
    H5Id a{H5Aopen(md.id, "window", H5P_DEFAULT), H5Aclose};
    H5Id t{H5Aget_type(a.id), H5Tclose};
    H5Id s{H5Aget_space(a.id), H5Sclose};
    EXPECT_EQ(H5Tget_class(t.id), H5T_FLOAT);
    EXPECT_EQ(H5Sget_simple_extent_npoints(s.id), 2);
    H5Id w{H5Aopen(md.id, "width", H5P_DEFAULT), H5Aclose};
    H5Id ws{H5Aget_space(w.id), H5Sclose};
    EXPECT_EQ(H5Sget_simple_extent_type(ws.id), H5S_SCALAR);
  }
}

TEST_F(FieldFile, LayoutThroughH5ls) {
  const std::string h5ls = GW_H5LS;
  ASSERT_FALSE(h5ls.empty() || h5ls.find("NOTFOUND") != std::string::npos)
      << "h5ls not found: install hdf5-tools (scripts/install-deps.sh)";
  const FieldSet fs = sample_set(true);
  const std::string p = path("map.h5");
  write(fs, p);
  FILE* pipe = ::popen(("'" + h5ls + "' -r '" + p + "' 2>&1").c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, pipe)) out += buf;
  ASSERT_EQ(::pclose(pipe), 0) << out;
  const std::vector<std::string> expected = {
      "/fields                  Group",
      "/fields/packing_fraction Group",
      "/fields/packing_fraction/count Dataset {7, 4}",
      "/fields/packing_fraction/error Dataset {7, 4}",
      "/fields/packing_fraction/value Dataset {7, 4}",
      "/fields/mach_number/value Dataset {7, 4}",
      "/fields/collisions/count Dataset {7, 4}",
      "/grid                    Group",
      "/grid/x_centres          Dataset {4}",
      "/grid/x_edges            Dataset {5}",
      "/grid/z_centres          Dataset {7}",
      "/grid/z_edges            Dataset {8}",
      "/h5md                    Group",
      "/h5md/author             Group",
      "/h5md/creator            Group",
      "/metadata                Group",
      "/parameters              Group",
      "/provenance              Group",
  };
  // h5ls pads names to a column; compare with whitespace runs collapsed.
  auto squash = [](std::string s) { return std::regex_replace(s, std::regex("\\s+"), " "); };
  const std::string flat = squash(out);
  for (const std::string& line : expected) {
    EXPECT_NE(flat.find(squash(line)), std::string::npos) << line << "\nin:\n" << out;
  }
  EXPECT_EQ(flat.find("mach_number/error"), std::string::npos) << out;
}

// A file as another writer (e.g. h5py) may produce it: fixed-length ASCII strings, 64-bit
// signed integers for every integer attribute, no link-creation order, no /h5md, /parameters
// or /metadata. docs/field-format.md promises the reader accepts all of these.
void write_foreign_file(const std::string& p) {
  H5Id f{H5Fcreate(p.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose};
  ASSERT_GE(f.id, 0);
  auto str = [](hid_t obj, const char* name, const std::string& v) {
    H5Id t{H5Tcopy(H5T_C_S1), H5Tclose};
    H5Tset_size(t.id, v.size() + 1);
    H5Id s{H5Screate(H5S_SCALAR), H5Sclose};
    H5Id a{H5Acreate2(obj, name, t.id, s.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
    ASSERT_GE(H5Awrite(a.id, t.id, v.c_str()), 0);
  };
  auto i64 = [](hid_t obj, const char* name, long long v) {
    H5Id s{H5Screate(H5S_SCALAR), H5Sclose};
    H5Id a{H5Acreate2(obj, name, H5T_STD_I64LE, s.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
    ASSERT_GE(H5Awrite(a.id, H5T_NATIVE_LLONG, &v), 0);
  };
  auto dset = [](hid_t loc, const char* name, const std::vector<double>& v) {
    const hsize_t n = v.size();
    H5Id s{H5Screate_simple(1, &n, nullptr), H5Sclose};
    H5Id d{H5Dcreate2(loc, name, H5T_IEEE_F64LE, s.id, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
           H5Dclose};
    ASSERT_GE(H5Dwrite(d.id, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), 0);
  };
  str(f.id, "format", "gw-fields");
  i64(f.id, "format_version", 1);
  H5Id prov{H5Gcreate2(f.id, "provenance", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose};
  for (const char* k : {"case_name", "case_toml", "program", "version", "git_commit", "created",
                        "command_line"}) {
    str(prov.id, k, "");
  }
  str(prov.id, "source", "continuum");
  i64(prov.id, "seed", 12);
  H5Id grid{H5Gcreate2(f.id, "grid", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose};
  i64(grid.id, "dimension", 1);
  dset(grid.id, "z_edges", {0.0, 1.0, 3.0});
  dset(grid.id, "z_centres", {0.5, 2.0});
  H5Id fields{H5Gcreate2(f.id, "fields", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose};
  for (const char* name : {"temperature", "pressure"}) {  // created out of alphabetical order
    H5Id g{H5Gcreate2(fields.id, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose};
    str(g.id, "units", "m g d");
    str(g.id, "description", name);
    i64(g.id, "derived", 0);
    dset(g.id, "value", {1.5, 2.5});
  }
}

TEST_F(FieldFile, ReadsFilesFromOtherWriters) {
  write_foreign_file(path("foreign.h5"));
  const FieldSet fs = read(path("foreign.h5"));
  EXPECT_EQ(fs.grid.z_edges, (std::vector<double>{0.0, 1.0, 3.0}));
  EXPECT_EQ(fs.provenance.source, "continuum");
  EXPECT_EQ(fs.provenance.seed, 12u);
  ASSERT_EQ(fs.fields.size(), 2u);
  // Without tracked creation order the reader falls back to alphabetical order.
  EXPECT_EQ(fs.fields[0].name, "pressure");
  EXPECT_EQ(fs.fields[1].name, "temperature");
  EXPECT_EQ(fs.at("temperature").value, (std::vector<double>{1.5, 2.5}));
  EXPECT_EQ(fs.at("temperature").description, "temperature");
  EXPECT_TRUE(fs.at("pressure").error.empty());
  EXPECT_TRUE(fs.metadata.empty());
}

// ------------------------------------------------------------------------------- refusals

TEST_F(FieldFile, RefusesMissingFile) {
  EXPECT_NE(read_error(path("nope.h5")).find("does not exist"), std::string::npos);
}

TEST_F(FieldFile, RefusesDirectory) {
  fsys::create_directory(path("d.h5"));
  EXPECT_NE(read_error(path("d.h5")).find("directory"), std::string::npos);
}

TEST_F(FieldFile, RefusesNonHdf5File) {
  write_text_atomically(path("text.h5"), "this is not HDF5\n");
  EXPECT_NE(read_error(path("text.h5")).find("not an HDF5 file"), std::string::npos);
  write_text_atomically(path("zero.h5"), "");
  EXPECT_NE(read_error(path("zero.h5")).find("not an HDF5 file"), std::string::npos);
}

TEST_F(FieldFile, RefusesHdf5WithoutFormatAttribute) {
  {
    H5Id f{H5Fcreate(path("other.h5").c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose};
    ASSERT_GE(f.id, 0);
  }
  EXPECT_NE(read_error(path("other.h5")).find("not a gw-fields file"), std::string::npos);
}

TEST_F(FieldFile, RefusesOtherFormatName) {
  write(sample_set(false), path("f.h5"));
  {
    H5Id f{H5Fopen(path("f.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose};
    H5Adelete(f.id, "format");
    H5Id t{H5Tcopy(H5T_C_S1), H5Tclose};
    H5Tset_size(t.id, 6);
    H5Id s{H5Screate(H5S_SCALAR), H5Sclose};
    H5Id a{H5Acreate2(f.id, "format", t.id, s.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
    ASSERT_GE(H5Awrite(a.id, t.id, "h5md!"), 0);  // fixed-length ASCII: reader accepts both kinds
  }
  EXPECT_NE(read_error(path("f.h5")).find("not a gw-fields file (format attribute is 'h5md!')"),
            std::string::npos);
}

TEST_F(FieldFile, RefusesNewerFormatVersion) {
  write(sample_set(false), path("f.h5"));
  {
    H5Id f{H5Fopen(path("f.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose};
    H5Id a{H5Aopen(f.id, "format_version", H5P_DEFAULT), H5Aclose};
    const int two = kFormatVersion + 1;
    ASSERT_GE(H5Awrite(a.id, H5T_NATIVE_INT, &two), 0);
  }
  const std::string msg = read_error(path("f.h5"));
  EXPECT_NE(msg.find("format_version 2 is newer"), std::string::npos) << msg;
}

TEST_F(FieldFile, RefusesTruncatedFile) {
  write(sample_set(true), path("f.h5"));
  const auto size = fsys::file_size(path("f.h5"));
  fsys::resize_file(path("f.h5"), size / 2);
  const std::string msg = read_error(path("f.h5"));
  EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
}

TEST_F(FieldFile, RefusesValueOfWrongLength) {
  write(sample_set(false), path("f.h5"));
  replace_dataset(path("f.h5"), "/fields/temperature/value", std::vector<double>(9, 1.0), {9});
  const std::string msg = read_error(path("f.h5"));
  EXPECT_NE(msg.find("/fields/temperature/value has shape [9], expected [10]"), std::string::npos)
      << msg;
}

TEST_F(FieldFile, RefusesValueOfWrongRank) {
  write(sample_set(true), path("f.h5"));
  replace_dataset(path("f.h5"), "/fields/temperature/value", std::vector<double>(28, 1.0), {28});
  const std::string msg = read_error(path("f.h5"));
  EXPECT_NE(msg.find("has shape [28], expected [7, 4]"), std::string::npos) << msg;
}

TEST_F(FieldFile, RefusesErrorShapeDifferentFromValue) {
  write(sample_set(true), path("f.h5"));
  replace_dataset(path("f.h5"), "/fields/temperature/error", std::vector<double>(28, 1.0), {4, 7});
  const std::string msg = read_error(path("f.h5"));
  EXPECT_NE(msg.find("/fields/temperature/error has shape [4, 7], expected [7, 4]"),
            std::string::npos)
      << msg;
}

TEST_F(FieldFile, RefusesEdgesNotIncreasing) {
  FieldSet fs = sample_set(false);
  write(fs, path("f.h5"));
  std::vector<double> edges = fs.grid.z_edges;
  std::swap(edges[4], edges[5]);
  replace_dataset(path("f.h5"), "/grid/z_edges", edges, {edges.size()});
  const std::string msg = read_error(path("f.h5"));
  EXPECT_NE(msg.find("z_edges not strictly increasing at index 5"), std::string::npos) << msg;
}

TEST_F(FieldFile, RefusesMissingValueAndMissingGroups) {
  write(sample_set(false), path("f.h5"));
  {
    H5Id f{H5Fopen(path("f.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose};
    ASSERT_GE(H5Ldelete(f.id, "/fields/temperature/value", H5P_DEFAULT), 0);
  }
  EXPECT_NE(read_error(path("f.h5")).find("missing dataset /fields/temperature/value"),
            std::string::npos);
  write(sample_set(false), path("g.h5"));
  {
    H5Id f{H5Fopen(path("g.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose};
    ASSERT_GE(H5Ldelete(f.id, "/grid", H5P_DEFAULT), 0);
  }
  EXPECT_NE(read_error(path("g.h5")).find("missing group /grid"), std::string::npos);
}

// ------------------------------------------------------------------------------- atomicity

TEST_F(FieldFile, InvalidSetNeverReplacesAGoodFile) {
  const FieldSet good = sample_set(false);
  write(good, path("f.h5"));
  const std::string h5_before = slurp(path("f.h5"));
  const std::string xmf_before = slurp(path("f.xmf"));

  FieldSet bad = sample_set(false);
  bad.fields[1].value.pop_back();
  try {
    write(bad, path("f.h5"));
    FAIL() << "write of an invalid set must throw";
  } catch (const gw::Error& e) {
    EXPECT_NE(std::string(e.what()).find(path("f.h5")), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("field 'temperature'"), std::string::npos) << e.what();
  }
  EXPECT_EQ(slurp(path("f.h5")), h5_before);
  EXPECT_EQ(slurp(path("f.xmf")), xmf_before);
  EXPECT_EQ(files_in(dir_), (std::vector<std::string>{"f.h5", "f.xmf"}));
  expect_identical(good, read(path("f.h5")));
}

TEST_F(FieldFile, InterruptedWriteNeverReplacesAGoodFile) {
  const FieldSet good = sample_set(false);
  write(good, path("f.h5"));
  const std::string before = slurp(path("f.h5"));
  // The same atomic path write() takes, interrupted after the HDF5 data went to the temporary
  // file (as a crash or Ctrl-C between writing and renaming would).
  EXPECT_THROW(write_atomically(path("f.h5"),
                                [&](const fsys::path& tmp) {
                                  detail::write_hdf5(sample_set(true), tmp.string());
                                  ASSERT_GT(fsys::file_size(tmp), 0u);
                                  throw gw::Error("interrupted");
                                }),
               gw::Error);
  EXPECT_EQ(slurp(path("f.h5")), before);
  EXPECT_EQ(files_in(dir_), (std::vector<std::string>{"f.h5", "f.xmf"}));
  expect_identical(good, read(path("f.h5")));
}

TEST_F(FieldFile, WriteFailureLeavesNoFile) {
  ::testing::internal::CaptureStderr();
  try {
    write(sample_set(false), path("missing_dir/f.h5"));
    ADD_FAILURE() << "writing into a missing directory must throw";
  } catch (const gw::Error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot write field file '" + path("missing_dir/f.h5")),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(write(sample_set(false), path("f.xmf")), gw::Error);  // would clash with sidecar
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "") << "no HDF5 error stack on stderr";
  EXPECT_TRUE(files_in(dir_).empty());
}

// ------------------------------------------------------------------------------- XDMF

// Minimal well-formedness: every element closed in order, one root.
void expect_well_formed_xml(const std::string& xml) {
  std::vector<std::string> stack;
  int roots = 0;
  std::size_t pos = 0;
  while ((pos = xml.find('<', pos)) != std::string::npos) {
    const std::size_t end = xml.find('>', pos);
    ASSERT_NE(end, std::string::npos) << "unterminated tag";
    const std::string tag = xml.substr(pos + 1, end - pos - 1);
    pos = end + 1;
    if (tag.empty() || tag[0] == '?' || tag[0] == '!') continue;
    const std::string name = tag.substr(tag[0] == '/' ? 1 : 0, tag.find_first_of(" /", 1) -
                                                                   (tag[0] == '/' ? 1 : 0));
    if (tag[0] == '/') {
      ASSERT_FALSE(stack.empty()) << "unexpected </" << name << ">";
      ASSERT_EQ(stack.back(), name);
      stack.pop_back();
    } else {
      if (stack.empty()) ++roots;
      if (tag.back() != '/') stack.push_back(name);
    }
  }
  EXPECT_TRUE(stack.empty()) << "unclosed <" << (stack.empty() ? "" : stack.back()) << ">";
  EXPECT_EQ(roots, 1);
}

void check_sidecar(const FieldSet& fs, const std::string& h5_path) {
  const std::string xmf_path = xdmf_path_for(h5_path);
  ASSERT_TRUE(fsys::exists(xmf_path));
  const std::string xml = slurp(xmf_path);
  expect_well_formed_xml(xml);
  EXPECT_NE(xml.find("<Xdmf Version=\"2.0\">"), std::string::npos);
  const std::string topology = "TopologyType=\"2DRectMesh\" Dimensions=\"" +
                               std::to_string(fs.grid.nz() + 1) + " " +
                               std::to_string(fs.grid.nx() + 1) + "\"";
  EXPECT_NE(xml.find(topology), std::string::npos) << xml;
  EXPECT_NE(xml.find("GeometryType=\"VXVY\""), std::string::npos);

  // Every HDF reference must name this file and an existing dataset of the declared size.
  H5Id f{H5Fopen(h5_path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
  ASSERT_GE(f.id, 0);
  const std::regex item("<DataItem Dimensions=\"([0-9 ]+)\"[^>]*Format=\"HDF\">([^:<]+):([^<]+)<");
  std::size_t references = 0;
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), item); it != std::sregex_iterator();
       ++it) {
    ++references;
    const std::string dims = (*it)[1], file = (*it)[2], dataset = (*it)[3];
    EXPECT_EQ(file, fsys::path(h5_path).filename().string());
    ASSERT_TRUE(exists(f.id, dataset)) << dataset;
    H5Id d{H5Dopen2(f.id, dataset.c_str(), H5P_DEFAULT), H5Dclose};
    H5Id s{H5Dget_space(d.id), H5Sclose};
    std::vector<hsize_t> shape(static_cast<std::size_t>(H5Sget_simple_extent_ndims(s.id)));
    H5Sget_simple_extent_dims(s.id, shape.data(), nullptr);
    std::string shape_str;
    for (hsize_t n : shape) {
      if (!shape_str.empty()) shape_str += ' ';
      shape_str += std::to_string(n);
    }
    EXPECT_EQ(dims, shape_str) << dataset;
  }
  std::size_t expected = fs.grid.dimension() == 2 ? 2 : 1;  // geometry
  std::size_t attributes = 0;
  for (const Field& field : fs.fields) {
    attributes += 1 + !field.error.empty() + !field.count.empty();
    EXPECT_NE(xml.find("<Attribute Name=\"" + field.name +
                       "\" AttributeType=\"Scalar\" Center=\"Cell\">"),
              std::string::npos)
        << field.name;
  }
  EXPECT_EQ(references, expected + attributes);
}

TEST_F(FieldFile, XdmfSidecar2d) {
  const FieldSet fs = sample_set(true);
  write(fs, path("map.h5"));
  check_sidecar(fs, path("map.h5"));
}

TEST_F(FieldFile, XdmfSidecar1dIsOneCellWide) {
  const FieldSet fs = sample_set(false);
  write(fs, path("profile.h5"));
  check_sidecar(fs, path("profile.h5"));
  EXPECT_NE(slurp(path("profile.xmf")).find("Format=\"XML\">0 1</DataItem>"), std::string::npos);
}

TEST(XdmfPath, SameStemAndDirectory) {
  EXPECT_EQ(xdmf_path_for("out/run.h5"), "out/run.xmf");
  EXPECT_EQ(xdmf_path_for("out/run.fields.h5"), "out/run.fields.xmf");
  EXPECT_EQ(xdmf_path_for("plain"), "plain.xmf");
}

}  // namespace
}  // namespace gw::fields
