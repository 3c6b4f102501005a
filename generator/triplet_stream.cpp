#include "generator/triplet_stream.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "core/error.h"
#include "core/fault_injection.h"
#include "core/file_util.h"

namespace cohex::generator {

TripletFormat triplet_format_for(const std::string& path) {
  const std::string ext = ".jsonl";
  bool lines =
      path.size() >= ext.size() && path.compare(path.size() - ext.size(), ext.size(), ext) == 0;
  return lines ? TripletFormat::kJsonLines : TripletFormat::kJsonArray;
}

TripletStreamWriter::TripletStreamWriter(const std::string& path,
                                         TripletFormat format,
                                         StreamPart part)
    : path_(path), format_(format), part_(part) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path p(path);
  if (p.has_parent_path()) fs::create_directories(p.parent_path(), ec);
  tmp_ = temp_sibling(p).string();
  const int fault = injected_fault("open", tmp_);
  file_ = fault ? nullptr : std::fopen(tmp_.c_str(), "wb");
  if (!file_) {
    throw UserError(path + ": cannot write file (" + std::strerror(fault ? fault : errno) + ")");
  }
}

TripletStreamWriter::~TripletStreamWriter() {
  if (file_) std::fclose(file_);
  if (!committed_) std::remove(tmp_.c_str());
}

void TripletStreamWriter::put(const std::string& text) {
  int e = injected_fault("write", tmp_);
  if (e == 0 && std::fwrite(text.data(), 1, text.size(), file_) != text.size()) e = errno;
  if (e != 0) throw UserError(path_ + ": write failed (" + std::strerror(e) + ")");
}

void TripletStreamWriter::add(const std::string& record) {
  if (format_ == TripletFormat::kJsonLines) {
    put(record);
    put("\n");
  } else {
    // "[\n" opens the array before its first record; every later record, also the first of
    // a later part, follows ",\n".
    put(count_ == 0 && part_.first ? "[\n" : ",\n");
    put(record);
  }
  ++count_;
}

void TripletStreamWriter::commit() {
  if (format_ == TripletFormat::kJsonArray && part_.last) {
    // An array with no record at all is "[]", as json.dump writes it.
    put(count_ == 0 && part_.first ? "[]" : "\n]");
  }
  int e = std::fflush(file_) == 0 ? 0 : errno;
  if (e == 0) e = injected_fault("fsync", tmp_);
  // core/file_util.cpp's policy: a file system that cannot sync this file (EINVAL, EROFS)
  // counts as synced; EIO or ENOSPC mean written data may be lost.
  if (e == 0 && ::fsync(::fileno(file_)) != 0 && errno != EINVAL && errno != EROFS) e = errno;
  if (e != 0) throw UserError(path_ + ": write failed (" + std::strerror(e) + ")");
  std::fclose(file_);
  file_ = nullptr;
  e = injected_fault("rename", path_);
  if (e == 0 && std::rename(tmp_.c_str(), path_.c_str()) != 0) e = errno;
  if (e != 0) {
    throw UserError(path_ + ": cannot rename temporary file into place (" + std::strerror(e) + ")");
  }
  committed_ = true;
}

}  // namespace cohex::generator
