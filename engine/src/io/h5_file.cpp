#include "bagnold/io/h5_file.hpp"

#include <mutex>
#include <type_traits>

#include <fmt/core.h>
#include <fmt/ranges.h>

#include "h5_detail.hpp"

namespace bagnold {
namespace h5detail {

void silence_hdf5_errors() {
  static std::once_flag once;
  std::call_once(once, [] { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); });
}

namespace {
herr_t innermost(unsigned n, const H5E_error2_t* err, void* out) {
  // The walk starts at the function that detected the error, whose text is the most specific;
  // its minor class ("Object not found") often says more than the text ("message type not
  // found"), so both are kept.
  if (n != 0) return 0;
  auto& msg = *static_cast<std::string*>(out);
  if (err->desc != nullptr) msg = err->desc;
  char minor[128] = "";
  if (H5Eget_msg(err->min_num, nullptr, minor, sizeof minor) > 0 && msg.find(minor) == std::string::npos)
    msg += std::string(" (") + minor + ")";
  return 0;
}
}  // namespace

std::string take_hdf5_message() {
  std::string msg;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, innermost, &msg);
  H5Eclear2(H5E_DEFAULT);
  return msg;
}

[[noreturn]] void fail(const std::string& operation, const std::string& object,
                       const std::string& file) {
  const std::string detail = take_hdf5_message();
  const std::string where =
      object == file ? fmt::format("'{}'", file) : fmt::format("'{}' in file '{}'", object, file);
  throw H5Error(fmt::format("HDF5: {} {} failed{}{}", operation, where, detail.empty() ? "" : ": ",
                            detail));
}

void check_path(const std::string& path, const std::string& file) {
  const bool ok = !path.empty() && path.front() == '/' &&
                  (path.size() == 1 || path.back() != '/') &&
                  path.find("//") == std::string::npos;
  if (!ok)
    throw H5Error(fmt::format("HDF5: path '{}' in file '{}' is not allowed; use an absolute "
                              "path such as \"/final/x\" (no empty components, no trailing '/')",
                              path, file));
}

Handle link_create_plist(const std::string& object, const std::string& file) {
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose, "create link property list", object, file);
  if (H5Pset_create_intermediate_group(lcpl.get(), 1) < 0)
    fail("set create-intermediate-group on", object, file);
  return lcpl;
}

}  // namespace h5detail

using h5detail::fail;
using h5detail::Handle;

H5File H5File::create(const std::string& path) {
  h5detail::silence_hdf5_errors();
  const hid_t id = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (id < 0) fail("create file", path, path);
  return H5File(id, path);
}

H5File H5File::open_read(const std::string& path, bool file_locking) {
  h5detail::silence_hdf5_errors();
  const Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "create file access properties for",
                    path, path);
  // ignore_when_disabled = true: on file systems without locks, open anyway (HDF5's own choice
  // when HDF5_USE_FILE_LOCKING=BEST_EFFORT).
  if (!file_locking && H5Pset_file_locking(fapl.get(), 0, 1) < 0)
    fail("disable file locking for", path, path);
  const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get());
  if (id < 0) fail("open file for reading", path, path);
  return H5File(id, path);
}

H5File::H5File(H5File&& other) noexcept
    : id_(std::exchange(other.id_, H5I_INVALID_HID)), filename_(std::move(other.filename_)) {}

H5File& H5File::operator=(H5File&& other) noexcept {
  if (this != &other) {
    close();
    id_ = std::exchange(other.id_, H5I_INVALID_HID);
    filename_ = std::move(other.filename_);
  }
  return *this;
}

H5File::~H5File() { close(); }

void H5File::close() noexcept {
  if (id_ >= 0) H5Fclose(id_);
  id_ = H5I_INVALID_HID;
}

bool H5File::exists(const std::string& path) const {
  h5detail::check_path(path, filename_);
  if (path == "/") return true;
  // H5Lexists fails (rather than answering false) when an intermediate group is missing, so
  // each prefix is checked in turn.
  for (std::size_t pos = path.find('/', 1);; pos = path.find('/', pos + 1)) {
    const std::string prefix = path.substr(0, pos);
    const htri_t found = H5Lexists(id_, prefix.c_str(), H5P_DEFAULT);
    if (found <= 0) {
      h5detail::take_hdf5_message();
      return false;
    }
    if (pos == std::string::npos) return true;
  }
}

hid_t H5File::open_or_create_object(const std::string& object_path) {
  if (exists(object_path)) {
    const hid_t obj = H5Oopen(id_, object_path.c_str(), H5P_DEFAULT);
    if (obj < 0) fail("open object", object_path, filename_);
    return obj;
  }
  const Handle lcpl = h5detail::link_create_plist(object_path, filename_);
  const hid_t group = H5Gcreate2(id_, object_path.c_str(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT);
  if (group < 0) fail("create group", object_path, filename_);
  return group;
}

namespace {

// Creates attribute `name` on `obj` (replacing an existing one) and writes one value.
// `count` 0: a scalar attribute; otherwise a one-dimensional one of `count` values.
void write_scalar_attribute(hid_t obj, const std::string& object_path, const std::string& name,
                            hid_t file_type, hid_t mem_type, const void* value,
                            const std::string& file, hsize_t count = 0) {
  const std::string where = object_path + "@" + name;
  const htri_t present = H5Aexists(obj, name.c_str());
  if (present < 0) fail("check attribute", where, file);
  if (present > 0 && H5Adelete(obj, name.c_str()) < 0) fail("replace attribute", where, file);
  const Handle space(count == 0 ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &count, nullptr), H5Sclose,
                     "create dataspace for", where, file);
  const Handle attr(H5Acreate2(obj, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                    H5Aclose, "create attribute", where, file);
  if (H5Awrite(attr.get(), mem_type, value) < 0) fail("write attribute", where, file);
}

Handle utf8_vlen_string_type(const std::string& where, const std::string& file) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose, "create string type for", where, file);
  if (H5Tset_size(type.get(), H5T_VARIABLE) < 0 || H5Tset_cset(type.get(), H5T_CSET_UTF8) < 0)
    fail("configure string type for", where, file);
  return type;
}

}  // namespace

void H5File::write_string_attribute(const std::string& object_path, const std::string& name,
                                    const std::string& value) {
  const Handle obj(open_or_create_object(object_path), H5Oclose);
  const Handle type = utf8_vlen_string_type(object_path + "@" + name, filename_);
  const char* text = value.c_str();
  write_scalar_attribute(obj.get(), object_path, name, type.get(), type.get(), &text, filename_);
}

void H5File::write_double_attribute(const std::string& object_path, const std::string& name,
                                    double value) {
  const Handle obj(open_or_create_object(object_path), H5Oclose);
  write_scalar_attribute(obj.get(), object_path, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value,
                         filename_);
}

void H5File::write_doubles_attribute(const std::string& object_path, const std::string& name,
                                     std::span<const double> values) {
  if (values.empty()) throw H5Error(fmt::format("HDF5: attribute '{}@{}' needs at least one value", object_path, name));
  const Handle obj(open_or_create_object(object_path), H5Oclose);
  write_scalar_attribute(obj.get(), object_path, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, values.data(), filename_,
                         values.size());
}

namespace {

// Opens attribute `name` of an existing object, with errors that name what is missing.
Handle open_attribute(hid_t file_id, const std::string& object_path, const std::string& name,
                      const std::string& file, bool object_exists) {
  const std::string where = object_path + "@" + name;
  if (!object_exists)
    throw H5Error(fmt::format("HDF5: read attribute '{}' in file '{}' failed: object '{}' not found",
                              where, file, object_path));
  const Handle obj(H5Oopen(file_id, object_path.c_str(), H5P_DEFAULT), H5Oclose, "open object",
                   object_path, file);
  const htri_t present = H5Aexists(obj.get(), name.c_str());
  if (present < 0) fail("check attribute", where, file);
  if (present == 0)
    throw H5Error(fmt::format("HDF5: read attribute '{}' in file '{}' failed: '{}' has no "
                              "attribute '{}'", where, file, object_path, name));
  Handle attr(H5Aopen(obj.get(), name.c_str(), H5P_DEFAULT), H5Aclose, "open attribute", where,
              file);
  const Handle space(H5Aget_space(attr.get()), H5Sclose, "get dataspace of", where, file);
  if (H5Sget_simple_extent_npoints(space.get()) != 1)
    throw H5Error(fmt::format("HDF5: read attribute '{}' in file '{}' failed: it is not a "
                              "single value", where, file));
  return attr;
}

}  // namespace

std::string H5File::read_string_attribute(const std::string& object_path,
                                          const std::string& name) const {
  const std::string where = object_path + "@" + name;
  const Handle attr = open_attribute(id_, object_path, name, filename_, exists(object_path));
  const Handle type(H5Aget_type(attr.get()), H5Tclose, "get type of", where, filename_);
  if (H5Tget_class(type.get()) != H5T_STRING)
    throw H5Error(fmt::format("HDF5: read string attribute '{}' in file '{}' failed: it is not "
                              "a string", where, filename_));
  // Variable-length (written here, and by h5py for str) and fixed-length strings both occur.
  const htri_t is_vlen = H5Tis_variable_str(type.get());
  if (is_vlen < 0) fail("inspect string type of", where, filename_);
  if (is_vlen > 0) {
    char* text = nullptr;
    if (H5Aread(attr.get(), type.get(), &text) < 0) fail("read attribute", where, filename_);
    std::string value = text != nullptr ? text : "";
    H5free_memory(text);
    return value;
  }
  const std::size_t size = H5Tget_size(type.get());
  std::string value(size, '\0');
  if (size > 0 && H5Aread(attr.get(), type.get(), value.data()) < 0)
    fail("read attribute", where, filename_);
  // Fixed-length strings are NUL-terminated or NUL-padded.
  value.resize(value.find('\0') == std::string::npos ? size : value.find('\0'));
  return value;
}

double H5File::read_double_attribute(const std::string& object_path, const std::string& name) const {
  const std::string where = object_path + "@" + name;
  const Handle attr = open_attribute(id_, object_path, name, filename_, exists(object_path));
  const Handle type(H5Aget_type(attr.get()), H5Tclose, "get type of", where, filename_);
  const H5T_class_t cls = H5Tget_class(type.get());
  if (cls != H5T_FLOAT && cls != H5T_INTEGER)
    throw H5Error(fmt::format("HDF5: read numeric attribute '{}' in file '{}' failed: it is not "
                              "a number", where, filename_));
  double value = 0.0;
  if (H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &value) < 0) fail("read attribute", where, filename_);
  return value;
}

template <class T>
void H5File::write_dataset_impl(const std::string& path, std::span<const T> data, hid_t file_type,
                                std::vector<hsize_t> dims) {
  if (dims.empty()) dims.push_back(data.size());
  hsize_t count = 1;
  for (hsize_t d : dims) count *= d;
  if (count != data.size())
    throw H5Error(fmt::format("HDF5: write dataset '{}' in file '{}' failed: dims [{}] hold {} "
                              "values but {} were given", path, filename_,
                              fmt::join(dims, ", "), count, data.size()));
  if (exists(path))
    throw H5Error(fmt::format("HDF5: write dataset '{}' in file '{}' failed: it already exists",
                              path, filename_));
  const Handle lcpl = h5detail::link_create_plist(path, filename_);
  const Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                     H5Sclose, "create dataspace for", path, filename_);
  const Handle dset(H5Dcreate2(id_, path.c_str(), file_type, space.get(), lcpl.get(), H5P_DEFAULT,
                               H5P_DEFAULT),
                    H5Dclose, "create dataset", path, filename_);
  if (!data.empty() &&
      H5Dwrite(dset.get(), h5detail::NativeType<T>::get(), H5S_ALL, H5S_ALL, H5P_DEFAULT,
               data.data()) < 0)
    fail("write dataset", path, filename_);
}

void H5File::write_dataset(const std::string& path, std::span<const double> data,
                           std::vector<hsize_t> dims) {
  write_dataset_impl(path, data, H5T_IEEE_F64LE, std::move(dims));
}

void H5File::write_dataset(const std::string& path, std::span<const std::int64_t> data,
                           std::vector<hsize_t> dims) {
  write_dataset_impl(path, data, H5T_STD_I64LE, std::move(dims));
}

template <class T>
std::vector<T> H5File::read_impl(const std::string& path, hid_t mem_type,
                                 std::vector<hsize_t>* dims) const {
  if (!exists(path))
    throw H5Error(fmt::format("HDF5: read dataset '{}' in file '{}' failed: not found", path,
                              filename_));
  const Handle dset(H5Dopen2(id_, path.c_str(), H5P_DEFAULT), H5Dclose, "open dataset", path,
                    filename_);
  const Handle type(H5Dget_type(dset.get()), H5Tclose, "get type of", path, filename_);
  const H5T_class_t cls = H5Tget_class(type.get());
  // Integers read as doubles are exact up to 2^53; doubles are never silently truncated to int.
  const bool convertible = std::is_floating_point_v<T> ? (cls == H5T_FLOAT || cls == H5T_INTEGER)
                                                       : cls == H5T_INTEGER;
  if (!convertible)
    throw H5Error(fmt::format("HDF5: read dataset '{}' in file '{}' failed: stored type is not "
                              "{}", path, filename_,
                              std::is_floating_point_v<T> ? "numeric" : "an integer"));
  const Handle space(H5Dget_space(dset.get()), H5Sclose, "get dataspace of", path, filename_);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) fail("get rank of", path, filename_);
  std::vector<hsize_t> shape(static_cast<std::size_t>(rank));
  if (rank > 0 && H5Sget_simple_extent_dims(space.get(), shape.data(), nullptr) < 0)
    fail("get shape of", path, filename_);
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  if (n < 0) fail("get size of", path, filename_);
  std::vector<T> out(static_cast<std::size_t>(n));
  if (n > 0 && H5Dread(dset.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    fail("read dataset", path, filename_);
  if (dims != nullptr) *dims = std::move(shape);
  return out;
}

std::vector<double> H5File::read_doubles(const std::string& path, std::vector<hsize_t>* dims) const {
  return read_impl<double>(path, H5T_NATIVE_DOUBLE, dims);
}

std::vector<std::int64_t> H5File::read_int64(const std::string& path,
                                             std::vector<hsize_t>* dims) const {
  return read_impl<std::int64_t>(path, H5T_NATIVE_INT64, dims);
}

void H5File::flush() {
  if (H5Fflush(id_, H5F_SCOPE_GLOBAL) < 0) fail("flush", "/", filename_);
}

}  // namespace bagnold
