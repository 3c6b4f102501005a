#include "datagen/triplet_stream.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "core/error.h"
#include "core/file_util.h"

namespace cohex::datagen {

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
  file_ = std::fopen(tmp_.c_str(), "wb");
  if (!file_) throw UserError(path + ": cannot write file (" + std::strerror(errno) + ")");
}

TripletStreamWriter::~TripletStreamWriter() {
  if (file_) std::fclose(file_);
  if (!committed_) std::remove(tmp_.c_str());
}

void TripletStreamWriter::put(const std::string& text) {
  if (std::fwrite(text.data(), 1, text.size(), file_) != text.size()) {
    throw UserError(path_ + ": write failed (disk full?)");
  }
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
  if (std::fflush(file_) != 0 || ::fsync(::fileno(file_)) != 0) {
    throw UserError(path_ + ": write failed (disk full?)");
  }
  std::fclose(file_);
  file_ = nullptr;
  std::error_code ec;
  std::filesystem::rename(tmp_, path_, ec);
  if (ec) throw UserError(path_ + ": cannot rename temporary file into place");
  committed_ = true;
}

}  // namespace cohex::datagen
