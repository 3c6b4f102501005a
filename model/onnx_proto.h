#pragma once
// The few ONNX protobuf messages an exported classifier needs (ModelProto, GraphProto,
// NodeProto, TensorProto, ValueInfoProto, AttributeProto, OperatorSetIdProto), written in the
// protobuf wire format directly, with the field numbers of onnx.proto (ONNX 1.12, IR version 8).
// Writing the bytes here keeps cohex off a second libprotobuf beside LibTorch's.

#include <torch/torch.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace cohex::model::onnx {

/// One protobuf message being written: fields are appended in the order called (protobuf
/// readers accept any order; repeated fields keep theirs).
class ProtoWriter {
 public:
  /// A varint field (wire type 0): int32/int64/enum/bool values; negative ones as protobuf
  /// writes int64, ten bytes of two's complement.
  void varint(int field, int64_t value);
  /// A float field (wire type 5, fixed32 little-endian).
  void float32(int field, float value);
  /// A length-delimited field (wire type 2): string, bytes or an embedded message's bytes.
  void bytes(int field, std::string_view data);
  /// The tag and length of a length-delimited field whose `length` bytes the caller appends to
  /// data() next (to write a large embedded message without copying it first).
  void length_prefix(int field, uint64_t length);
  /// A packed repeated int64 field (wire type 2 of varints).
  void packed_int64(int field, const std::vector<int64_t>& values);
  /// The message's bytes so far.
  const std::string& data() const { return data_; }
  std::string& data() { return data_; }

 private:
  void tag(int field, int wire_type);
  void raw_varint(uint64_t value);
  std::string data_;
};

/// TensorProto.DataType values.
enum class ElemType : int { kFloat = 1, kInt64 = 7, kBool = 9, kFloat16 = 10 };

/// A TensorProto named `name` holding `tensor` (float32, float16, int64 or bool; any other
/// dtype is std::invalid_argument) as raw_data in little-endian order, row-major.
std::string tensor_proto(const std::string& name, const torch::Tensor& tensor);

/// Offsets of tensors in an external data file are multiples of this (a page, so that ONNX
/// Runtime can map them).
constexpr uint64_t kExternalAlignment = 4096;

/// The TensorProto of `tensor` with its values appended to `data` (zero-padded first to
/// kExternalAlignment) rather than held: data_location EXTERNAL and external_data entries
/// location, offset and length.
std::string external_tensor_proto(const std::string& name,
                                  const torch::Tensor& tensor,
                                  const std::string& location,
                                  std::string* data);

/// One dimension of a graph input or output: a fixed size or a named symbolic one.
struct Dim {
  int64_t value = -1;  // >= 0: fixed size
  std::string param;   // used when value < 0, e.g. "batch"
};

/// A ValueInfoProto: a tensor-typed graph input or output.
std::string value_info(const std::string& name, ElemType type, const std::vector<Dim>& dims);

/// A node attribute (AttributeProto) of one of the kinds the export uses.
struct Attribute {
  enum class Kind { kInt, kFloat, kInts, kTensor };
  std::string name;
  Kind kind = Kind::kInt;
  int64_t i = 0;
  float f = 0;
  std::vector<int64_t> ints;
  std::string tensor;  // a TensorProto's bytes (tensor_proto)

  static Attribute of_int(std::string name, int64_t v);
  static Attribute of_float(std::string name, float v);
  static Attribute of_ints(std::string name, std::vector<int64_t> v);
  static Attribute of_tensor(std::string name, std::string tensor_bytes);
};

/// A NodeProto of the default (ai.onnx) domain.
std::string node_proto(const std::string& op_type,
                       const std::vector<std::string>& inputs,
                       const std::vector<std::string>& outputs,
                       const std::string& name,
                       const std::vector<Attribute>& attributes);

/// A graph under construction: nodes, initializers, inputs and outputs, each appended as its
/// serialised message, then written as one ModelProto.
class GraphBuilder {
 public:
  /// Adds a node computing `op_type` of `inputs`; returns its single output's name (fresh:
  /// "<op_type>_<n>").
  std::string add(const std::string& op_type,
                  const std::vector<std::string>& inputs,
                  const std::vector<Attribute>& attributes = {});
  /// As add, with `outputs` fresh outputs; returns their names.
  std::vector<std::string> add_multi(const std::string& op_type,
                                     const std::vector<std::string>& inputs,
                                     int outputs,
                                     const std::vector<Attribute>& attributes = {});
  /// As add, with the output named `output` (a graph output's name).
  void add_named(const std::string& output,
                 const std::string& op_type,
                 const std::vector<std::string>& inputs,
                 const std::vector<Attribute>& attributes = {});
  /// Adds an initializer named `name` with `tensor`'s values; returns `name`.
  std::string initializer(const std::string& name, const torch::Tensor& tensor);
  /// A fresh int64 initializer of shape [values.size()] (or a scalar when `scalar`).
  std::string int64s(const std::vector<int64_t>& values, bool scalar = false);
  /// A fresh float32 scalar initializer.
  std::string float_scalar(float value);
  /// Declares a graph input / output.
  void input(const std::string& name, ElemType type, const std::vector<Dim>& dims);
  void output(const std::string& name, ElemType type, const std::vector<Dim>& dims);
  /// Bytes of initializers so far (for the 2 GB protobuf limit).
  uint64_t initializer_bytes() const { return initializer_bytes_; }
  /// From now on, initializers of at least `threshold` bytes are stored outside the model, as
  /// ONNX's external data: their bytes appended to external_bytes() at offsets aligned to
  /// kExternalAlignment, each TensorProto naming `location` (the data file's name, relative to
  /// the model file), its offset and length (onnx.external_data_helper's layout).
  void store_externally(const std::string& location, uint64_t threshold = 1024);
  /// The external data file's bytes (empty unless store_externally was called).
  const std::string& external_bytes() const { return external_; }

  /// The ModelProto: IR version 8, the default domain at `opset`, producer "cohex", the graph
  /// named `graph_name`, metadata_props from `metadata` (key, value pairs).
  std::string model_proto(const std::string& graph_name,
                          int64_t opset,
                          const std::string& producer_version,
                          const std::vector<std::pair<std::string, std::string>>& metadata) const;

 private:
  std::string fresh(const std::string& stem);
  std::vector<std::string> nodes_, initializers_, inputs_, outputs_;
  uint64_t initializer_bytes_ = 0;
  std::string location_;    // the external data file's name; empty: every tensor inline
  uint64_t threshold_ = 0;  // tensors of at least this many bytes go to external_
  std::string external_;
  int64_t counter_ = 0;
};

}  // namespace cohex::model::onnx
