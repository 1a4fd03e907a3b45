#include "common/io/hdf5_file.hpp"

#include <hdf5.h>

#include <algorithm>
#include <optional>
#include <stdexcept>
#include <utility>

#include "common/core/error.hpp"
#include "common/io/atomic_file.hpp"

namespace valvesim::io {
namespace {

const char* const kWriteFix = "check that the folder is writable and the disk is not full";
const char* const kCorruptFix =
    "the file may be truncated or not written by valvesim; write it again, or check it with "
    "h5dump -H";

// Closes an HDF5 identifier when it goes out of scope.
class Handle {
 public:
  Handle(hid_t id, herr_t (*closer)(hid_t)) : id_(id), closer_(closer) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() {
    if (id_ >= 0) closer_(id_);
  }
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*closer_)(hid_t);
};

void silence_hdf5() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

/// Sets an object-creation property list (file, group, dataset) to store no creation and
/// modification times, so that the same content gives the same bytes (bitwise-reproducible
/// results).
void untimed(hid_t plist) { H5Pset_obj_track_times(plist, 0); }

herr_t collect_error(unsigned /*n*/, const H5E_error2_t* err, void* client) {
  auto* messages = static_cast<std::vector<std::string>*>(client);
  if (err != nullptr && err->desc != nullptr && err->desc[0] != '\0') {
    messages->emplace_back(err->desc);
  }
  return 0;
}

// The most specific message on HDF5's error stack (read before any other HDF5 call,
// which would clear the stack).
std::string hdf5_reason() {
  std::vector<std::string> messages;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, collect_error, &messages);
  H5Eclear2(H5E_DEFAULT);
  if (messages.empty()) return "no detail from HDF5";
  return messages.front();
}

std::string normalize(const std::string& object) {
  if (object.empty() || object.front() != '/') return "/" + object;
  return object;
}

std::vector<hsize_t> to_hsize(const std::vector<std::uint64_t>& dims) {
  return std::vector<hsize_t>(dims.begin(), dims.end());
}

std::uint64_t product(const std::vector<std::uint64_t>& dims) {
  std::uint64_t n = 1;
  for (std::uint64_t d : dims) n *= d;
  return n;
}

std::string dims_text(const std::vector<std::uint64_t>& dims) {
  std::string s = "(";
  for (std::size_t i = 0; i < dims.size(); ++i) {
    if (i > 0) s += ", ";
    s += std::to_string(dims[i]);
  }
  return s + (dims.size() == 1 ? ",)" : ")");
}

}  // namespace

struct Hdf5File::Impl {
  std::filesystem::path path;
  hid_t file = -1;
  bool writable = false;
  std::optional<AtomicFile> temp;  // set for files from create()

  ~Impl() {
    if (file >= 0) H5Fclose(file);
    // temp's destructor removes the uncommitted temporary file.
  }

  [[noreturn]] void fail(const std::string& object, const std::string& problem,
                         const char* fix = kCorruptFix) const {
    throw Error(problem, file_context(path, object), fix);
  }
  [[noreturn]] void fail_hdf5(const std::string& object, const std::string& action,
                              const char* fix = kCorruptFix) const {
    const std::string reason = hdf5_reason();
    fail(object, "HDF5 could not " + action + " (" + reason + ")", fix);
  }

  bool exists(const std::string& object) const {
    const std::string p = normalize(object);
    if (p == "/") return true;
    std::size_t pos = 1;
    while (true) {
      const std::size_t slash = p.find('/', pos);
      const std::string prefix = p.substr(0, slash);
      if (prefix.size() > 1 && prefix.back() != '/') {
        if (H5Lexists(file, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
      }
      if (slash == std::string::npos) break;
      pos = slash + 1;
    }
    return H5Oexists_by_name(file, p.c_str(), H5P_DEFAULT) > 0;
  }

  // H5I_GROUP or H5I_DATASET for an existing object, H5I_BADID otherwise.
  H5I_type_t object_type(const std::string& object) const {
    if (!exists(object)) return H5I_BADID;
    Handle obj(H5Oopen(file, normalize(object).c_str(), H5P_DEFAULT), H5Oclose);
    return obj.ok() ? H5Iget_type(obj.get()) : H5I_BADID;
  }

  // Before creating `p`: it must not exist, and no existing parent may be a dataset.
  void check_can_create(const std::string& p) const {
    if (exists(p)) {
      fail(p, "dataset already exists",
           "each dataset is written once; choose another name or write a new file");
    }
    for (std::size_t slash = p.find('/', 1); slash != std::string::npos;
         slash = p.find('/', slash + 1)) {
      const std::string parent = p.substr(0, slash);
      if (object_type(parent) == H5I_DATASET) {
        fail(p, "cannot create it: '" + parent + "' is a dataset, not a group",
             "choose a path whose parents are groups");
      }
    }
  }

  // Creates the groups above `p` that do not exist yet (untimed).
  void make_parent_groups(const std::string& p) {
    for (std::size_t k = p.find('/', 1); k != std::string::npos; k = p.find('/', k + 1)) {
      const std::string g = p.substr(0, k);
      if (exists(g)) continue;
      Handle gcpl(H5Pcreate(H5P_GROUP_CREATE), H5Pclose);
      untimed(gcpl.get());
      Handle h(H5Gcreate2(file, g.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), H5Gclose);
      if (!h.ok()) fail_hdf5(g, "create the group", kWriteFix);
    }
  }

  void write(const std::string& dataset, const void* data, hid_t file_type, hid_t mem_type,
             const std::vector<std::uint64_t>& dims) {
    const std::string p = normalize(dataset);
    check_can_create(p);
    make_parent_groups(p);
    const std::vector<hsize_t> h = to_hsize(dims);
    Handle space(dims.empty() ? H5Screate(H5S_SCALAR)
                              : H5Screate_simple(static_cast<int>(h.size()), h.data(), nullptr),
                 H5Sclose);
    if (!space.ok()) fail_hdf5(p, "create a dataspace of shape " + dims_text(dims));
    Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    untimed(dcpl.get());
    Handle d(
        H5Dcreate2(file, p.c_str(), file_type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
        H5Dclose);
    if (!d.ok()) fail_hdf5(p, "create the dataset", kWriteFix);
    if (product(dims) > 0 && H5Dwrite(d.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) {
      fail_hdf5(p, "write the dataset", kWriteFix);
    }
  }

  // Opens an attribute after checking it exists; `cls` receives its type class.
  hid_t open_attribute(const std::string& object, const std::string& name) const {
    const std::string p = normalize(object);
    if (!exists(p)) fail(p, "no group or dataset at this path", "check the path with h5dump -H");
    const htri_t has = H5Aexists_by_name(file, p.c_str(), name.c_str(), H5P_DEFAULT);
    if (has < 0) fail_hdf5(p, "look up attribute '" + name + "'");
    if (has == 0) {
      fail(p, "no attribute '" + name + "'", "check the attribute name with h5dump -A");
    }
    const hid_t a = H5Aopen_by_name(file, p.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
    if (a < 0) fail_hdf5(p, "open attribute '" + name + "'");
    return a;
  }

  template <typename T>
  std::vector<T> read(const std::string& dataset, hid_t mem_type, bool integers_only,
                      std::vector<std::uint64_t>* dims_out) const {
    const std::string p = normalize(dataset);
    if (!exists(p)) {
      fail(p, "no dataset at this path",
           "check the dataset name (list them with h5dump -H); the file may come from an older "
           "or unfinished run");
    }
    if (object_type(p) != H5I_DATASET) {
      fail(p, "this is a group, not a dataset",
           "give the path of a dataset (h5dump -H lists them)");
    }
    Handle d(H5Dopen2(file, p.c_str(), H5P_DEFAULT), H5Dclose);
    if (!d.ok()) fail_hdf5(p, "open the dataset");
    Handle type(H5Dget_type(d.get()), H5Tclose);
    const H5T_class_t cls = H5Tget_class(type.get());
    if (cls != H5T_INTEGER && (integers_only || cls != H5T_FLOAT)) {
      fail(p, std::string("dataset is not ") + (integers_only ? "integer" : "numeric"),
           "read it with the matching function (read for floating point, read_int64 for "
           "integers)");
    }
    Handle space(H5Dget_space(d.get()), H5Sclose);
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank < 0) fail_hdf5(p, "read the dataset's shape");
    std::vector<hsize_t> h(static_cast<std::size_t>(rank));
    if (rank > 0) H5Sget_simple_extent_dims(space.get(), h.data(), nullptr);
    std::vector<std::uint64_t> dims(h.begin(), h.end());
    std::vector<T> values(static_cast<std::size_t>(product(dims)));
    if (!values.empty() &&
        H5Dread(d.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0) {
      fail_hdf5(p, "read the dataset");
    }
    if (dims_out != nullptr) *dims_out = std::move(dims);
    return values;
  }

  void write_attribute(const std::string& object, const std::string& name, hid_t type,
                       const void* value) {
    const std::string p = normalize(object);
    if (name.empty()) throw std::invalid_argument("HDF5 attribute name must not be empty");
    if (!exists(p)) {
      fail(p, "cannot set attribute '" + name + "': no group or dataset at this path",
           "write the dataset (or call create_group) before setting its attributes");
    }
    Handle obj(H5Oopen(file, p.c_str(), H5P_DEFAULT), H5Oclose);
    if (!obj.ok()) fail_hdf5(p, "open the object", kWriteFix);
    const htri_t has = H5Aexists(obj.get(), name.c_str());
    if (has > 0 && H5Adelete(obj.get(), name.c_str()) < 0) {
      fail_hdf5(p, "replace attribute '" + name + "'", kWriteFix);
    }
    Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    Handle a(H5Acreate2(obj.get(), name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
             H5Aclose);
    if (!a.ok()) fail_hdf5(p, "create attribute '" + name + "'", kWriteFix);
    if (H5Awrite(a.get(), type, value) < 0) {
      fail_hdf5(p, "write attribute '" + name + "'", kWriteFix);
    }
  }
};

Hdf5File::Hdf5File(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Hdf5File::Hdf5File(Hdf5File&& other) noexcept = default;
Hdf5File& Hdf5File::operator=(Hdf5File&& other) noexcept = default;
Hdf5File::~Hdf5File() = default;

Hdf5File Hdf5File::create(const std::filesystem::path& path) {
  silence_hdf5();
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->temp.emplace(path);  // creates the folder, throws Error if it cannot
  Handle fcpl(H5Pcreate(H5P_FILE_CREATE), H5Pclose);
  untimed(fcpl.get());  // the root group
  impl->file = H5Fcreate(impl->temp->temp_path().c_str(), H5F_ACC_TRUNC, fcpl.get(), H5P_DEFAULT);
  if (impl->file < 0) {
    const std::string reason = hdf5_reason();
    throw Error(
        "cannot create HDF5 file '" + impl->temp->temp_path().string() + "' (" + reason + ")",
        file_context(path), kWriteFix);
  }
  impl->writable = true;
  return Hdf5File(std::move(impl));
}

Hdf5File Hdf5File::open_read(const std::filesystem::path& path) {
  silence_hdf5();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw Error("HDF5 file not found", file_context(path),
                "check the path, or run the stage that writes this file first");
  }
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw Error("not a regular file", file_context(path), "give the path of an .h5 file");
  }
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (impl->file < 0) {
    const std::string reason = hdf5_reason();
    throw Error("cannot open as an HDF5 file (" + reason + ")", file_context(path), kCorruptFix);
  }
  return Hdf5File(std::move(impl));
}

Hdf5File::Impl& Hdf5File::impl() const {
  if (!impl_ || impl_->file < 0) throw std::logic_error("Hdf5File used after close()");
  silence_hdf5();
  return *impl_;
}

Hdf5File::Impl& Hdf5File::writable_impl() const {
  Impl& i = impl();
  if (!i.writable) {
    throw Error("file was opened for reading only", file_context(i.path),
                "create the file with Hdf5File::create to write it");
  }
  return i;
}

const std::filesystem::path& Hdf5File::path() const {
  static const std::filesystem::path kNone;
  return impl_ ? impl_->path : kNone;
}
bool Hdf5File::is_open() const { return impl_ && impl_->file >= 0; }
bool Hdf5File::is_writable() const { return is_open() && impl_->writable; }

void Hdf5File::flush() {
  Impl& i = writable_impl();
  if (H5Fflush(i.file, H5F_SCOPE_GLOBAL) < 0) i.fail_hdf5("/", "flush the file", kWriteFix);
}

void Hdf5File::close() {
  if (!is_open()) return;
  silence_hdf5();
  Impl& i = *impl_;
  const hid_t file = i.file;
  i.file = -1;
  if (H5Fclose(file) < 0) {
    const std::string reason = hdf5_reason();
    throw Error("HDF5 could not close the file (" + reason + "); nothing was kept",
                file_context(i.path), kWriteFix);
  }
  if (i.temp) i.temp->commit();
}

void Hdf5File::write(const std::string& dataset, const double* data,
                     const std::vector<std::uint64_t>& dims) {
  writable_impl().write(dataset, data, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, dims);
}
void Hdf5File::write(const std::string& dataset, const std::int64_t* data,
                     const std::vector<std::uint64_t>& dims) {
  writable_impl().write(dataset, data, H5T_STD_I64LE, H5T_NATIVE_INT64, dims);
}
void Hdf5File::write(const std::string& dataset, const std::int32_t* data,
                     const std::vector<std::uint64_t>& dims) {
  writable_impl().write(dataset, data, H5T_STD_I32LE, H5T_NATIVE_INT32, dims);
}

namespace {
template <typename T>
void check_size(const std::string& dataset, const std::vector<T>& values,
                const std::vector<std::uint64_t>& dims) {
  if (product(dims) != values.size()) {
    throw std::invalid_argument("HDF5 dataset '" + dataset + "': shape " + dims_text(dims) +
                                " needs " + std::to_string(product(dims)) + " values, got " +
                                std::to_string(values.size()));
  }
}
}  // namespace

void Hdf5File::write(const std::string& dataset, const std::vector<double>& values) {
  write(dataset, values.data(), {values.size()});
}
void Hdf5File::write(const std::string& dataset, const std::vector<std::int64_t>& values) {
  write(dataset, values.data(), {values.size()});
}
void Hdf5File::write(const std::string& dataset, const std::vector<std::int32_t>& values) {
  write(dataset, values.data(), {values.size()});
}
void Hdf5File::write(const std::string& dataset, const std::vector<double>& values,
                     const std::vector<std::uint64_t>& dims) {
  check_size(dataset, values, dims);
  write(dataset, values.data(), dims);
}
void Hdf5File::write(const std::string& dataset, const std::vector<std::int64_t>& values,
                     const std::vector<std::uint64_t>& dims) {
  check_size(dataset, values, dims);
  write(dataset, values.data(), dims);
}
void Hdf5File::write(const std::string& dataset, const std::vector<std::int32_t>& values,
                     const std::vector<std::uint64_t>& dims) {
  check_size(dataset, values, dims);
  write(dataset, values.data(), dims);
}
void Hdf5File::write(const std::string& dataset, const Eigen::Matrix3Xd& points) {
  // Column-major 3 x N is the same memory as row-major N x 3.
  write(dataset, points.data(), {static_cast<std::uint64_t>(points.cols()), 3});
}
void Hdf5File::write(const std::string& dataset, const Eigen::MatrixXd& matrix) {
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> row_major = matrix;
  write(dataset, row_major.data(),
        {static_cast<std::uint64_t>(matrix.rows()), static_cast<std::uint64_t>(matrix.cols())});
}
void Hdf5File::write(const std::string& dataset, const Eigen::VectorXd& vector) {
  write(dataset, vector.data(), {static_cast<std::uint64_t>(vector.size())});
}

void Hdf5File::create_group(const std::string& group) {
  Impl& i = writable_impl();
  const std::string p = normalize(group);
  if (i.exists(p)) {
    if (i.object_type(p) != H5I_GROUP) {
      i.fail(p, "a dataset exists where a group was asked for",
             "choose a group name that is not a dataset");
    }
    return;
  }
  i.check_can_create(p);
  i.make_parent_groups(p);
  Handle gcpl(H5Pcreate(H5P_GROUP_CREATE), H5Pclose);
  untimed(gcpl.get());
  Handle g(H5Gcreate2(i.file, p.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), H5Gclose);
  if (!g.ok()) i.fail_hdf5(p, "create the group", kWriteFix);
}

void Hdf5File::write_attribute(const std::string& object, const std::string& name, double value) {
  writable_impl().write_attribute(object, name, H5T_NATIVE_DOUBLE, &value);
}
void Hdf5File::write_attribute(const std::string& object, const std::string& name,
                               std::int64_t value) {
  writable_impl().write_attribute(object, name, H5T_NATIVE_INT64, &value);
}
void Hdf5File::write_attribute(const std::string& object, const std::string& name,
                               const std::string& value) {
  Impl& i = writable_impl();
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  const char* text = value.c_str();
  i.write_attribute(object, name, type.get(), &text);
}

void Hdf5File::append_row(const std::string& dataset, const std::vector<double>& row) {
  Impl& i = writable_impl();
  const std::string p = normalize(dataset);
  if (row.empty()) throw std::invalid_argument("append_row('" + p + "'): empty row");
  const hsize_t n = row.size();
  if (!i.exists(p)) {
    i.check_can_create(p);
    const hsize_t dims[2] = {0, n};
    const hsize_t max_dims[2] = {H5S_UNLIMITED, n};
    const hsize_t chunk[2] = {std::max<hsize_t>(1, 4096 / n), n};  // ~32 KiB chunks
    Handle space(H5Screate_simple(2, dims, max_dims), H5Sclose);
    Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    H5Pset_chunk(dcpl.get(), 2, chunk);
    untimed(dcpl.get());
    i.make_parent_groups(p);
    Handle d(H5Dcreate2(i.file, p.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, dcpl.get(),
                        H5P_DEFAULT),
             H5Dclose);
    if (!d.ok()) i.fail_hdf5(p, "create the time-series dataset", kWriteFix);
  }
  if (i.object_type(p) != H5I_DATASET) {
    i.fail(p, "this is a group, not a time-series dataset", "choose another dataset name");
  }
  Handle d(H5Dopen2(i.file, p.c_str(), H5P_DEFAULT), H5Dclose);
  if (!d.ok()) i.fail_hdf5(p, "open the time-series dataset");
  hsize_t dims[2] = {0, 0};
  hsize_t max_dims[2] = {0, 0};
  {
    Handle space(H5Dget_space(d.get()), H5Sclose);
    if (H5Sget_simple_extent_ndims(space.get()) != 2) {
      i.fail(p, "dataset is not a 2-D time series", "append rows to a dataset made by append_row");
    }
    H5Sget_simple_extent_dims(space.get(), dims, max_dims);
  }
  if (max_dims[0] != H5S_UNLIMITED) {
    i.fail(p, "dataset is not extendible (it was written with write(), not append_row())",
           "use a separate dataset name for the time series");
  }
  if (dims[1] != n) {
    i.fail(p,
           "row has " + std::to_string(row.size()) + " values but the time series has " +
               std::to_string(dims[1]) + " columns",
           "append rows with the same columns as the first row");
  }
  const hsize_t new_dims[2] = {dims[0] + 1, n};
  if (H5Dset_extent(d.get(), new_dims) < 0) i.fail_hdf5(p, "extend the time series", kWriteFix);
  Handle file_space(H5Dget_space(d.get()), H5Sclose);
  const hsize_t start[2] = {dims[0], 0};
  const hsize_t count[2] = {1, n};
  H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr);
  Handle mem_space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  if (H5Dwrite(d.get(), H5T_NATIVE_DOUBLE, mem_space.get(), file_space.get(), H5P_DEFAULT,
               row.data()) < 0) {
    i.fail_hdf5(p, "write the row", kWriteFix);
  }
}

std::vector<double> Hdf5File::read(const std::string& dataset,
                                   std::vector<std::uint64_t>* dims) const {
  return impl().read<double>(dataset, H5T_NATIVE_DOUBLE, false, dims);
}

std::vector<std::int64_t> Hdf5File::read_int64(const std::string& dataset,
                                               std::vector<std::uint64_t>* dims) const {
  return impl().read<std::int64_t>(dataset, H5T_NATIVE_INT64, true, dims);
}

Eigen::Matrix3Xd Hdf5File::read_points(const std::string& dataset) const {
  std::vector<std::uint64_t> dims;
  const std::vector<double> values = read(dataset, &dims);
  if (dims.size() != 2 || dims[1] != 3) {
    impl().fail(normalize(dataset),
                "expected a point set of shape (N, 3), found " + dims_text(dims),
                "give a dataset of 3-D points");
  }
  Eigen::Matrix3Xd points(3, static_cast<Eigen::Index>(dims[0]));
  std::copy(values.begin(), values.end(), points.data());
  return points;
}

std::string Hdf5File::read_attribute_string(const std::string& object,
                                            const std::string& name) const {
  const Impl& i = impl();
  const std::string p = normalize(object);
  Handle a(i.open_attribute(p, name), H5Aclose);
  Handle type(H5Aget_type(a.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING) {
    i.fail(p, "attribute '" + name + "' is not a string", "read it as a number");
  }
  Handle space(H5Aget_space(a.get()), H5Sclose);
  if (H5Sget_simple_extent_npoints(space.get()) != 1) {
    i.fail(p, "attribute '" + name + "' is not a single string", "read it with h5py");
  }
  if (H5Tis_variable_str(type.get()) > 0) {
    Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem.get(), H5T_VARIABLE);
    H5Tset_cset(mem.get(), H5Tget_cset(type.get()));
    char* text = nullptr;
    if (H5Aread(a.get(), mem.get(), &text) < 0) i.fail_hdf5(p, "read attribute '" + name + "'");
    std::string out = text != nullptr ? text : "";
    H5free_memory(text);
    return out;
  }
  const std::size_t size = H5Tget_size(type.get());
  std::string out(size, '\0');
  if (H5Aread(a.get(), type.get(), out.data()) < 0) {
    i.fail_hdf5(p, "read attribute '" + name + "'");
  }
  out.resize(std::min(out.find('\0'), out.size()));
  while (!out.empty() && out.back() == ' ') out.pop_back();  // space-padded strings
  return out;
}

double Hdf5File::read_attribute_double(const std::string& object, const std::string& name) const {
  const Impl& i = impl();
  const std::string p = normalize(object);
  Handle a(i.open_attribute(p, name), H5Aclose);
  Handle type(H5Aget_type(a.get()), H5Tclose);
  const H5T_class_t cls = H5Tget_class(type.get());
  Handle space(H5Aget_space(a.get()), H5Sclose);
  if ((cls != H5T_FLOAT && cls != H5T_INTEGER) || H5Sget_simple_extent_npoints(space.get()) != 1) {
    i.fail(p, "attribute '" + name + "' is not a single number", "read it with the matching type");
  }
  double value = 0.0;
  if (H5Aread(a.get(), H5T_NATIVE_DOUBLE, &value) < 0) {
    i.fail_hdf5(p, "read attribute '" + name + "'");
  }
  return value;
}

std::int64_t Hdf5File::read_attribute_int64(const std::string& object,
                                            const std::string& name) const {
  const Impl& i = impl();
  const std::string p = normalize(object);
  Handle a(i.open_attribute(p, name), H5Aclose);
  Handle type(H5Aget_type(a.get()), H5Tclose);
  Handle space(H5Aget_space(a.get()), H5Sclose);
  if (H5Tget_class(type.get()) != H5T_INTEGER || H5Sget_simple_extent_npoints(space.get()) != 1) {
    i.fail(p, "attribute '" + name + "' is not a single integer", "read it with the matching type");
  }
  std::int64_t value = 0;
  if (H5Aread(a.get(), H5T_NATIVE_INT64, &value) < 0) {
    i.fail_hdf5(p, "read attribute '" + name + "'");
  }
  return value;
}

bool Hdf5File::exists(const std::string& object) const { return impl().exists(object); }

bool Hdf5File::has_attribute(const std::string& object, const std::string& name) const {
  const Impl& i = impl();
  const std::string p = normalize(object);
  if (!i.exists(p)) return false;
  return H5Aexists_by_name(i.file, p.c_str(), name.c_str(), H5P_DEFAULT) > 0;
}

}  // namespace valvesim::io
