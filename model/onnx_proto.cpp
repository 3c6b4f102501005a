#include "model/onnx_proto.h"

#include <cstring>
#include <stdexcept>

namespace cohex::model::onnx {

namespace {

// Field numbers of onnx.proto (ONNX 1.12).
namespace model_field {
constexpr int kIrVersion = 1, kProducerName = 2, kProducerVersion = 3, kGraph = 7, kOpsetImport = 8,
              kMetadataProps = 14;
}
namespace opset_field {
constexpr int kDomain = 1, kVersion = 2;
}
namespace graph_field {
constexpr int kNode = 1, kName = 2, kInitializer = 5, kInput = 11, kOutput = 12;
}
namespace node_field {
constexpr int kInput = 1, kOutput = 2, kName = 3, kOpType = 4, kAttribute = 5;
}
namespace attr_field {
constexpr int kName = 1, kF = 2, kI = 3, kT = 5, kInts = 8, kType = 20;
}
namespace attr_type {  // AttributeProto.AttributeType
constexpr int kFloat = 1, kInt = 2, kTensor = 4, kInts = 7;
}
namespace tensor_field {
constexpr int kDims = 1, kDataType = 2, kName = 8, kRawData = 9, kExternalData = 13,
              kDataLocation = 14;
constexpr int kExternal = 1;  // TensorProto.DataLocation.EXTERNAL
}  // namespace tensor_field
namespace value_info_field {
constexpr int kName = 1, kType = 2;
}
constexpr int kTypeTensor = 1;                        // TypeProto.tensor_type
constexpr int kTensorElemType = 1, kTensorShape = 2;  // TypeProto.Tensor
constexpr int kShapeDim = 1;                          // TensorShapeProto.dim
constexpr int kDimValue = 1, kDimParam = 2;           // TensorShapeProto.Dimension
constexpr int kStringKey = 1, kStringValue = 2;       // StringStringEntryProto
constexpr int64_t kIrVersion = 8;                     // ONNX 1.12's IR_VERSION

size_t varint_size(uint64_t v) {
  size_t n = 1;
  while (v >= 0x80) {
    v >>= 7;
    ++n;
  }
  return n;
}

ElemType elem_type_of(const torch::Tensor& t) {
  switch (t.scalar_type()) {
    case torch::kFloat32:
      return ElemType::kFloat;
    case torch::kFloat16:
      return ElemType::kFloat16;
    case torch::kInt64:
      return ElemType::kInt64;
    case torch::kBool:
      return ElemType::kBool;
    default:
      throw std::invalid_argument(std::string("ONNX export: unsupported tensor dtype ") +
                                  c10::toString(t.scalar_type()));
  }
}

}  // namespace

void ProtoWriter::raw_varint(uint64_t v) {
  while (v >= 0x80) {
    data_.push_back(static_cast<char>((v & 0x7f) | 0x80));
    v >>= 7;
  }
  data_.push_back(static_cast<char>(v));
}

void ProtoWriter::tag(int field, int wire_type) {
  raw_varint((static_cast<uint64_t>(field) << 3) | static_cast<uint64_t>(wire_type));
}

void ProtoWriter::varint(int field, int64_t value) {
  tag(field, 0);
  raw_varint(static_cast<uint64_t>(value));
}

void ProtoWriter::float32(int field, float value) {
  tag(field, 5);
  char bytes[4];
  std::memcpy(bytes, &value, 4);  // little-endian hosts only (x86-64, AArch64)
  data_.append(bytes, 4);
}

void ProtoWriter::length_prefix(int field, uint64_t length) {
  tag(field, 2);
  raw_varint(length);
}

void ProtoWriter::bytes(int field, std::string_view data) {
  length_prefix(field, data.size());
  data_.append(data.data(), data.size());
}

void ProtoWriter::packed_int64(int field, const std::vector<int64_t>& values) {
  ProtoWriter packed;
  for (int64_t v : values) packed.raw_varint(static_cast<uint64_t>(v));
  bytes(field, packed.data());
}

namespace {

// A TensorProto's dims, data type and name: what inline and external tensors share.
ProtoWriter tensor_header(const std::string& name, const torch::Tensor& t) {
  ProtoWriter w;
  w.packed_int64(tensor_field::kDims, t.sizes().vec());
  w.varint(tensor_field::kDataType, static_cast<int>(elem_type_of(t)));
  w.bytes(tensor_field::kName, name);
  return w;
}

}  // namespace

std::string tensor_proto(const std::string& name, const torch::Tensor& tensor) {
  const torch::Tensor t = tensor.detach().cpu().contiguous();
  ProtoWriter w = tensor_header(name, t);
  w.bytes(tensor_field::kRawData,
          std::string_view(static_cast<const char*>(t.data_ptr()), t.numel() * t.element_size()));
  return std::move(w.data());
}

std::string external_tensor_proto(const std::string& name,
                                  const torch::Tensor& tensor,
                                  const std::string& location,
                                  std::string* data) {
  const torch::Tensor t = tensor.detach().cpu().contiguous();
  const uint64_t offset =
      (data->size() + kExternalAlignment - 1) / kExternalAlignment * kExternalAlignment;
  const auto length = static_cast<uint64_t>(t.numel() * t.element_size());
  data->resize(offset);
  data->append(static_cast<const char*>(t.data_ptr()), length);
  ProtoWriter w = tensor_header(name, t);
  for (const auto& [key, value] :
       std::vector<std::pair<std::string, std::string>>{{"location", location},
                                                        {"offset", std::to_string(offset)},
                                                        {"length", std::to_string(length)}}) {
    ProtoWriter entry;
    entry.bytes(kStringKey, key);
    entry.bytes(kStringValue, value);
    w.bytes(tensor_field::kExternalData, entry.data());
  }
  w.varint(tensor_field::kDataLocation, tensor_field::kExternal);
  return std::move(w.data());
}

std::string value_info(const std::string& name, ElemType type, const std::vector<Dim>& dims) {
  ProtoWriter shape;
  for (const Dim& d : dims) {
    ProtoWriter dim;
    if (d.value >= 0) {
      dim.varint(kDimValue, d.value);
    } else {
      dim.bytes(kDimParam, d.param);
    }
    shape.bytes(kShapeDim, dim.data());
  }
  ProtoWriter tensor_type;
  tensor_type.varint(kTensorElemType, static_cast<int>(type));
  tensor_type.bytes(kTensorShape, shape.data());
  ProtoWriter type_proto;
  type_proto.bytes(kTypeTensor, tensor_type.data());
  ProtoWriter w;
  w.bytes(value_info_field::kName, name);
  w.bytes(value_info_field::kType, type_proto.data());
  return std::move(w.data());
}

Attribute Attribute::of_int(std::string name, int64_t v) {
  Attribute a;
  a.name = std::move(name);
  a.kind = Kind::kInt;
  a.i = v;
  return a;
}

Attribute Attribute::of_float(std::string name, float v) {
  Attribute a;
  a.name = std::move(name);
  a.kind = Kind::kFloat;
  a.f = v;
  return a;
}

Attribute Attribute::of_ints(std::string name, std::vector<int64_t> v) {
  Attribute a;
  a.name = std::move(name);
  a.kind = Kind::kInts;
  a.ints = std::move(v);
  return a;
}

Attribute Attribute::of_tensor(std::string name, std::string tensor_bytes) {
  Attribute a;
  a.name = std::move(name);
  a.kind = Kind::kTensor;
  a.tensor = std::move(tensor_bytes);
  return a;
}

std::string node_proto(const std::string& op_type,
                       const std::vector<std::string>& inputs,
                       const std::vector<std::string>& outputs,
                       const std::string& name,
                       const std::vector<Attribute>& attributes) {
  ProtoWriter w;
  for (const auto& in : inputs) w.bytes(node_field::kInput, in);
  for (const auto& out : outputs) w.bytes(node_field::kOutput, out);
  w.bytes(node_field::kName, name);
  w.bytes(node_field::kOpType, op_type);
  for (const Attribute& a : attributes) {
    ProtoWriter attr;
    attr.bytes(attr_field::kName, a.name);
    switch (a.kind) {
      case Attribute::Kind::kInt:
        attr.varint(attr_field::kI, a.i);
        attr.varint(attr_field::kType, attr_type::kInt);
        break;
      case Attribute::Kind::kFloat:
        attr.float32(attr_field::kF, a.f);
        attr.varint(attr_field::kType, attr_type::kFloat);
        break;
      case Attribute::Kind::kInts:
        // Unpacked, as onnx's own helper writes repeated int64 attributes.
        for (int64_t v : a.ints) attr.varint(attr_field::kInts, v);
        attr.varint(attr_field::kType, attr_type::kInts);
        break;
      case Attribute::Kind::kTensor:
        attr.bytes(attr_field::kT, a.tensor);
        attr.varint(attr_field::kType, attr_type::kTensor);
        break;
    }
    w.bytes(node_field::kAttribute, attr.data());
  }
  return std::move(w.data());
}

std::string GraphBuilder::fresh(const std::string& stem) {
  return stem + "_" + std::to_string(counter_++);
}

std::vector<std::string> GraphBuilder::add_multi(const std::string& op_type,
                                                 const std::vector<std::string>& inputs,
                                                 int outputs,
                                                 const std::vector<Attribute>& attributes) {
  std::vector<std::string> names;
  for (int i = 0; i < outputs; ++i) names.push_back(fresh(op_type));
  nodes_.push_back(node_proto(op_type, inputs, names, fresh("node_" + op_type), attributes));
  return names;
}

std::string GraphBuilder::add(const std::string& op_type,
                              const std::vector<std::string>& inputs,
                              const std::vector<Attribute>& attributes) {
  return add_multi(op_type, inputs, 1, attributes)[0];
}

void GraphBuilder::add_named(const std::string& output,
                             const std::string& op_type,
                             const std::vector<std::string>& inputs,
                             const std::vector<Attribute>& attributes) {
  nodes_.push_back(node_proto(op_type, inputs, {output}, fresh("node_" + op_type), attributes));
}

std::string GraphBuilder::initializer(const std::string& name, const torch::Tensor& tensor) {
  const auto bytes = static_cast<uint64_t>(tensor.numel() * tensor.element_size());
  initializers_.push_back(!location_.empty() && bytes >= threshold_
                              ? external_tensor_proto(name, tensor, location_, &external_)
                              : tensor_proto(name, tensor));
  initializer_bytes_ += bytes;
  return name;
}

void GraphBuilder::store_externally(const std::string& location, uint64_t threshold) {
  location_ = location;
  threshold_ = threshold;
}

std::string GraphBuilder::int64s(const std::vector<int64_t>& values, bool scalar) {
  torch::Tensor t = torch::tensor(values, torch::kInt64);
  if (scalar) t = t.reshape({});
  return initializer(fresh("const"), t);
}

std::string GraphBuilder::float_scalar(float value) {
  return initializer(fresh("const"), torch::full({}, value, torch::kFloat32));
}

void GraphBuilder::input(const std::string& name, ElemType type, const std::vector<Dim>& dims) {
  inputs_.push_back(value_info(name, type, dims));
}

void GraphBuilder::output(const std::string& name, ElemType type, const std::vector<Dim>& dims) {
  outputs_.push_back(value_info(name, type, dims));
}

std::string GraphBuilder::model_proto(
    const std::string& graph_name,
    int64_t opset,
    const std::string& producer_version,
    const std::vector<std::pair<std::string, std::string>>& metadata) const {
  // The graph's fields, in onnx.proto order; its length is summed first so that the weights
  // are copied once, straight into the model's bytes.
  const std::vector<std::pair<int, const std::vector<std::string>*>> parts = {
      {graph_field::kNode, &nodes_},
      {graph_field::kInitializer, &initializers_},
      {graph_field::kInput, &inputs_},
      {graph_field::kOutput, &outputs_}};
  ProtoWriter name;
  name.bytes(graph_field::kName, graph_name);
  uint64_t graph_size = name.data().size();
  for (const auto& [field, messages] : parts) {
    for (const auto& m : *messages) {
      graph_size +=
          varint_size(static_cast<uint64_t>(field) << 3) + varint_size(m.size()) + m.size();
    }
  }
  ProtoWriter w;
  w.varint(model_field::kIrVersion, kIrVersion);
  w.bytes(model_field::kProducerName, "cohex");
  w.bytes(model_field::kProducerVersion, producer_version);
  ProtoWriter opset_id;
  opset_id.bytes(opset_field::kDomain, "");
  opset_id.varint(opset_field::kVersion, opset);
  w.bytes(model_field::kOpsetImport, opset_id.data());
  for (const auto& [key, value] : metadata) {
    ProtoWriter entry;
    entry.bytes(kStringKey, key);
    entry.bytes(kStringValue, value);
    w.bytes(model_field::kMetadataProps, entry.data());
  }
  // The graph: tag and length, then its fields appended in place.
  w.data().reserve(w.data().size() + 16 + graph_size);
  w.length_prefix(model_field::kGraph, graph_size);
  w.data() += name.data();
  for (const auto& [field, messages] : parts) {
    for (const auto& m : *messages) {
      w.length_prefix(field, m.size());
      w.data() += m;
    }
  }
  return std::move(w.data());
}

}  // namespace cohex::model::onnx
