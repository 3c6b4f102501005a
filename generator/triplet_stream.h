#pragma once
// Streaming output of generated triplets: records are written as they are made, so
// that memory stays flat at any count, in the authors' JSON array (format_triplets_json's bytes)
// or as JSON Lines. A shard of a sharded run writes its part of the array so that the shards'
// files, concatenated in order, are the bytes of the single run.

#include <cstdio>
#include <string>

namespace cohex::generator {

/// How a triplet file is laid out.
enum class TripletFormat {
  kJsonArray,  // the authors' JSON array (json.dump(indent=1))
  kJsonLines,  // one record per line
};

/// kJsonLines for a path ending in ".jsonl", else kJsonArray.
TripletFormat triplet_format_for(const std::string& path);

/// Where a writer's records sit in the whole output.
struct StreamPart {
  bool first = true;  // the part that opens the array ("[\n")
  bool last = true;   // the part that closes it ("\n]")
};

/// Writes formatted records (format_triplet_element or format_triplet_line, as `format` says)
/// into a temporary sibling of `path`, renamed into place by commit(); destroyed uncommitted,
/// it removes the temporary file.
class TripletStreamWriter {
 public:
  TripletStreamWriter(const std::string& path, TripletFormat format, StreamPart part = {});
  ~TripletStreamWriter();
  TripletStreamWriter(const TripletStreamWriter&) = delete;
  TripletStreamWriter& operator=(const TripletStreamWriter&) = delete;

  /// Appends one formatted record.
  void add(const std::string& record);

  /// Records written so far.
  long long count() const { return count_; }

  /// Closes the array (for the last part), flushes, syncs and renames into place.
  void commit();

 private:
  void put(const std::string& text);

  std::string path_;
  std::string tmp_;
  TripletFormat format_;
  StreamPart part_;
  std::FILE* file_ = nullptr;
  long long count_ = 0;
  bool committed_ = false;
};

}  // namespace cohex::generator
