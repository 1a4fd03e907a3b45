#pragma once
// valvesim::io::Hdf5File — the project's HDF5 result files (HDF5 C API, pimpl).
//
// Layout conventions (see common/io/README.md for h5py users):
// - datasets are row-major as HDF5 always is; dims are listed slowest first, exactly
//   as h5py's `.shape` shows them. A point set Eigen::Matrix3Xd (3 x N) is stored
//   with dims {N, 3}, so h5py shows shape (N, 3) and row i is point i.
// - doubles are IEEE 64-bit little-endian, integers 64- or 32-bit signed.
// - intermediate groups are created as needed ("/solid/displacement").
// - string attributes are variable-length UTF-8 scalars (h5py returns `str`).
// - append_row() builds a 2-D (rows, columns) time series with an unlimited first
//   dimension; name its columns with a "columns" attribute ("t [s],ux [m],uy [m]").
//
// Files made by create() are written under a temporary name in the same folder and
// only renamed to the final name by close(); a run that dies before close() leaves
// no file that looks complete. No HDF5 header is included here (the project links
// the Open MPI flavour of HDF5, VTK another one; never mix their handles).
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace valvesim::io {

class Hdf5File {
 public:
  /// Creates a new file for writing (parent folders are created). The data goes to
  /// "<path>.tmp.<pid>.<n>" until close() renames it onto `path`.
  /// @throws valvesim::Error naming the file if it cannot be created.
  static Hdf5File create(const std::filesystem::path& path);

  /// Opens an existing file read-only.
  /// @throws valvesim::Error naming the file if it is missing or not an HDF5 file.
  static Hdf5File open_read(const std::filesystem::path& path);

  Hdf5File(Hdf5File&& other) noexcept;
  Hdf5File& operator=(Hdf5File&& other) noexcept;
  Hdf5File(const Hdf5File&) = delete;
  Hdf5File& operator=(const Hdf5File&) = delete;
  /// Closes the file; a file from create() that was not close()d is discarded.
  ~Hdf5File();

  /// The final path of the file (not the temporary name).
  const std::filesystem::path& path() const;
  bool is_open() const;
  bool is_writable() const;

  /// Flushes buffered data to the (temporary) file without closing it.
  void flush();
  /// Closes the file; for a file from create(), renames it to its final name.
  /// Does nothing if already closed. @throws valvesim::Error on failure.
  void close();

  // ---- writing (files from create() only). A dataset is written once: writing an
  // existing path throws Error. Object paths may omit the leading '/'.

  /// Writes prod(dims) values from `data`; dims empty = a scalar dataset.
  void write(const std::string& dataset, const double* data,
             const std::vector<std::uint64_t>& dims);
  void write(const std::string& dataset, const std::int64_t* data,
             const std::vector<std::uint64_t>& dims);
  void write(const std::string& dataset, const std::int32_t* data,
             const std::vector<std::uint64_t>& dims);
  /// 1-D dataset of values.size() elements.
  void write(const std::string& dataset, const std::vector<double>& values);
  void write(const std::string& dataset, const std::vector<std::int64_t>& values);
  void write(const std::string& dataset, const std::vector<std::int32_t>& values);
  /// values in row-major order with the given dims. @throws std::invalid_argument if
  /// prod(dims) != values.size().
  void write(const std::string& dataset, const std::vector<double>& values,
             const std::vector<std::uint64_t>& dims);
  void write(const std::string& dataset, const std::vector<std::int64_t>& values,
             const std::vector<std::uint64_t>& dims);
  void write(const std::string& dataset, const std::vector<std::int32_t>& values,
             const std::vector<std::uint64_t>& dims);
  /// 3 x N points -> dims {N, 3} (h5py shape (N, 3)).
  void write(const std::string& dataset, const Eigen::Matrix3Xd& points);
  /// rows x cols matrix -> dims {rows, cols}, element (i, j) at [i, j] as in Eigen.
  void write(const std::string& dataset, const Eigen::MatrixXd& matrix);
  /// n-vector -> dims {n}.
  void write(const std::string& dataset, const Eigen::VectorXd& vector);

  /// Creates a group (and its parents); nothing happens if it exists.
  void create_group(const std::string& group);

  /// Sets a scalar attribute on an existing group or dataset ("/" is the root),
  /// replacing an attribute of the same name. @throws Error if the object is missing.
  void write_attribute(const std::string& object, const std::string& name, double value);
  void write_attribute(const std::string& object, const std::string& name, std::int64_t value);
  void write_attribute(const std::string& object, const std::string& name, int value) {
    write_attribute(object, name, static_cast<std::int64_t>(value));
  }
  void write_attribute(const std::string& object, const std::string& name,
                       const std::string& value);
  void write_attribute(const std::string& object, const std::string& name, const char* value) {
    write_attribute(object, name, std::string(value));
  }

  /// Appends one row to a 2-D extendible dataset (rows, row.size()), creating it
  /// (chunked, unlimited first dimension) on the first call.
  /// @throws Error if the dataset exists with another column count or is not extendible;
  ///         std::invalid_argument if row is empty.
  void append_row(const std::string& dataset, const std::vector<double>& row);

  // ---- reading (any open file)

  /// All values of a numeric dataset, converted to double, in row-major order; its
  /// dims are stored in *dims when given (empty for a scalar dataset).
  std::vector<double> read(const std::string& dataset,
                           std::vector<std::uint64_t>* dims = nullptr) const;
  /// All values of an integer dataset as int64.
  std::vector<std::int64_t> read_int64(const std::string& dataset,
                                       std::vector<std::uint64_t>* dims = nullptr) const;
  /// A dataset of dims {N, 3} as 3 x N points. @throws Error for other shapes.
  Eigen::Matrix3Xd read_points(const std::string& dataset) const;

  std::string read_attribute_string(const std::string& object, const std::string& name) const;
  double read_attribute_double(const std::string& object, const std::string& name) const;
  std::int64_t read_attribute_int64(const std::string& object, const std::string& name) const;

  /// True if a group or dataset exists at `object` ("/" always exists).
  bool exists(const std::string& object) const;
  bool has_attribute(const std::string& object, const std::string& name) const;

 private:
  struct Impl;
  explicit Hdf5File(std::unique_ptr<Impl> impl);
  Impl& impl() const;
  Impl& writable_impl() const;

  std::unique_ptr<Impl> impl_;
};

}  // namespace valvesim::io
