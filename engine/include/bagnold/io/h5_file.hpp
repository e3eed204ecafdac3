#pragma once
// Thin RAII wrapper over the HDF5 C API for the run output (layout: CONTRACT_RUN.md).
//
// Paths are absolute HDF5 paths ("/final/x"); missing parent groups are created on demand.
// Every HDF5 failure becomes bagnold::H5Error naming the operation, the object path, the file
// and HDF5's own innermost message; HDF5's automatic error-stack printing is switched off
// (process-wide, H5Eset_auto2) the first time a file is created or opened.
//
// What is on disk when (serial HDF5 1.10, no SWMR):
//   * after flush() (and after every automatic write of H5TimeSeries) the file is complete
//     and consistent on disk: if the writer is then killed, everything written so far reads back;
//   * while the writer still has the file open, HDF5 1.10 holds a file lock, so a reader in
//     another process can open it only with locking disabled (open_read(path, false), or
//     h5py.File(path, "r", locking=False), or HDF5_USE_FILE_LOCKING=FALSE in the reader's
//     environment before HDF5 starts); it then sees the state of the last flush, provided the
//     writer is not in the middle of a write at that moment (no SWMR: a read that overlaps a
//     write can fail or see a partial table; retry it).
#include <hdf5.h>

#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace bagnold {

class H5Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class H5File {
 public:
  /// Creates (truncating) `path` for writing.
  static H5File create(const std::string& path);
  /// Opens an existing file read-only. `file_locking = false` lets it open a file that a live
  /// writer still holds (see above); the default keeps HDF5's locking.
  static H5File open_read(const std::string& path, bool file_locking = true);

  H5File(H5File&& other) noexcept;
  H5File& operator=(H5File&& other) noexcept;
  H5File(const H5File&) = delete;
  H5File& operator=(const H5File&) = delete;
  ~H5File();

  /// Attributes on a group or dataset; a missing object is created as a group. An existing
  /// attribute of the same name is replaced. Strings are variable-length UTF-8.
  void write_string_attribute(const std::string& object_path, const std::string& name,
                              const std::string& value);
  void write_double_attribute(const std::string& object_path, const std::string& name,
                              double value);
  /// A one-dimensional array attribute (e.g. a profile's time window [start, end]).
  void write_doubles_attribute(const std::string& object_path, const std::string& name,
                               std::span<const double> values);

  /// Writes a new dataset (an existing one is an error). `dims` gives the shape (row-major);
  /// its product must equal data.size(). Empty `dims` means one-dimensional of data.size().
  void write_dataset(const std::string& path, std::span<const double> data,
                     std::vector<hsize_t> dims);
  void write_dataset(const std::string& path, std::span<const std::int64_t> data,
                     std::vector<hsize_t> dims);

  /// Reads a whole dataset (converted to the requested type); its shape goes to *dims if given.
  std::vector<double> read_doubles(const std::string& path, std::vector<hsize_t>* dims = nullptr) const;
  std::vector<std::int64_t> read_int64(const std::string& path,
                                       std::vector<hsize_t>* dims = nullptr) const;
  std::string read_string_attribute(const std::string& object_path, const std::string& name) const;
  double read_double_attribute(const std::string& object_path, const std::string& name) const;

  /// True if every component of `path` exists (groups, datasets; "/" always exists).
  bool exists(const std::string& path) const;

  /// Writes all buffered HDF5 data and metadata to disk (H5Fflush).
  void flush();

  const std::string& filename() const { return filename_; }
  /// The raw HDF5 file id, for H5TimeSeries; the H5File keeps ownership.
  hid_t id() const { return id_; }

 private:
  H5File(hid_t id, std::string filename) : id_(id), filename_(std::move(filename)) {}
  void close() noexcept;
  hid_t open_or_create_object(const std::string& object_path);
  template <class T>
  void write_dataset_impl(const std::string& path, std::span<const T> data, hid_t file_type,
                          std::vector<hsize_t> dims);
  template <class T>
  std::vector<T> read_impl(const std::string& path, hid_t mem_type, std::vector<hsize_t>* dims) const;

  hid_t id_ = H5I_INVALID_HID;
  std::string filename_;
};

/// An extensible table of named double columns stored as one 1-D chunked dataset per column,
/// `<group>/<column>` (e.g. "/timeseries/strain"). Rows are buffered and written, followed by
/// an H5Fflush, every `flush_every` rows, on flush() and on destruction, so a run killed between
/// writes loses at most `flush_every` - 1 rows and everything earlier reads back.
/// The H5File must outlive the H5TimeSeries.
class H5TimeSeries {
 public:
  H5TimeSeries(H5File& file, const std::string& group, std::vector<std::string> columns,
               std::size_t flush_every = 256);
  H5TimeSeries(H5TimeSeries&& other) noexcept;
  H5TimeSeries& operator=(H5TimeSeries&&) = delete;
  H5TimeSeries(const H5TimeSeries&) = delete;
  H5TimeSeries& operator=(const H5TimeSeries&) = delete;
  /// Writes the buffered rows; a failure here cannot throw, so it is reported on stderr.
  ~H5TimeSeries();

  /// One value per column, in the order given to the constructor.
  void append(std::span<const double> row);
  /// Writes the buffered rows and flushes the file to disk.
  void flush();

  const std::vector<std::string>& columns() const { return columns_; }
  std::size_t rows() const { return written_ + buffered_rows(); }  ///< appended so far
  std::size_t rows_on_disk() const { return written_; }

 private:
  std::size_t buffered_rows() const { return columns_.empty() ? 0 : buffer_.size() / columns_.size(); }
  void write_buffer();
  void close() noexcept;

  H5File* file_ = nullptr;
  std::string group_;
  std::vector<std::string> columns_;
  std::vector<hid_t> datasets_;
  std::vector<double> buffer_;  ///< row-major, buffered_rows() x columns_.size()
  std::size_t flush_every_ = 256;
  std::size_t written_ = 0;
};

}  // namespace bagnold
