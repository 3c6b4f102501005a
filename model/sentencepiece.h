#pragma once
// SentencePiece through a privately loaded shim (see model/spm_shim/spm_shim.cpp for why).

#include <filesystem>
#include <string>
#include <vector>

namespace cohex::model {

/// A loaded SentencePiece model (libsentencepiece, behind dlopen).
///
/// Not copyable; thread-compatible (const methods may be called concurrently).
class SentencePiece {
 public:
  /// Loads `path` (an spm.model). Throws UserError naming the file on failure.
  explicit SentencePiece(const std::filesystem::path& path);
  ~SentencePiece();
  SentencePiece(const SentencePiece&) = delete;
  SentencePiece& operator=(const SentencePiece&) = delete;

  /// Piece ids of `text` (sentencepiece's Encode: normalisation and segmentation included).
  std::vector<int> encode(const std::string& text) const;

  /// The piece string of an id in [0, piece_size()).
  std::string id_to_piece(int id) const;

  /// The id of a piece, or unk_id() if absent.
  int piece_to_id(const std::string& piece) const;

  int piece_size() const;
  int unk_id() const;

  /// Trains a model (SentencePieceTrainer::Train with spm_train-style flags, e.g.
  /// "--input=a.txt --model_prefix=out/spm --vocab_size=2000"). Throws UserError on failure.
  static void train(const std::string& flags);

 private:
  void* handle_ = nullptr;
};

}  // namespace cohex::model
