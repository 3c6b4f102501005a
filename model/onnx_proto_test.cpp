// The protobuf encoder of model/onnx_proto.h against the wire format's documented bytes, and
// the graph interface onnx_model_bytes declares per architecture. (ONNX Runtime's and
// onnx.checker's verdicts on whole exports: tests/onnx_integration_test.cpp.)

#include "model/onnx_proto.h"

#include <gtest/gtest.h>

#include "model/auto.h"
#include "model/onnx_export.h"

namespace cohex::model {
namespace {

TEST(OnnxProto, WritesTheWireFormat) {
  onnx::ProtoWriter w;
  w.varint(1, 150);  // protobuf's encoding guide: field 1 = 150 is 08 96 01
  EXPECT_EQ(w.data(), std::string("\x08\x96\x01", 3));
  onnx::ProtoWriter s;
  s.bytes(2, "testing");  // 12 07 74 65 73 74 69 6e 67
  EXPECT_EQ(s.data(), std::string("\x12\x07testing", 9));
  onnx::ProtoWriter n;
  n.varint(3, -1);  // int64 −1: ten bytes, 0xff × 9 then 0x01
  EXPECT_EQ(n.data(), std::string("\x18\xff\xff\xff\xff\xff\xff\xff\xff\xff\x01", 11));
  onnx::ProtoWriter f;
  f.float32(2, 1.0f);  // wire type 5, little-endian 0x3f800000
  EXPECT_EQ(f.data(), std::string("\x15\x00\x00\x80\x3f", 5));
  onnx::ProtoWriter p;
  p.packed_int64(1, {3, 270});  // 0a 03 03 8e 02
  EXPECT_EQ(p.data(), std::string("\x0a\x03\x03\x8e\x02", 5));
}

TEST(OnnxProto, TensorHoldsDimsTypeNameAndRawData) {
  const std::string t = onnx::tensor_proto("w", torch::tensor({1, 2}, torch::kInt64));
  // dims [2] packed, data_type INT64 (7), name "w", raw_data 16 little-endian bytes.
  const std::string expected = std::string("\x0a\x01\x02\x10\x07\x42\x01w\x4a\x10", 10) +
                               std::string("\x01\0\0\0\0\0\0\0\x02\0\0\0\0\0\0\0", 16);
  EXPECT_EQ(t, expected);
}

// External data: each tensor's bytes at a page-aligned offset of the data file, the proto
// holding dims, type, name, the entries location/offset/length and data_location EXTERNAL.
TEST(OnnxProto, ExternalTensorsArePageAlignedInTheDataFile) {
  std::string data;
  const std::string a =
      onnx::external_tensor_proto("a", torch::tensor({1, 2}, torch::kInt64), "m.onnx_data", &data);
  EXPECT_EQ(data.size(), 16u);
  const std::string b =
      onnx::external_tensor_proto("b", torch::tensor({7}, torch::kInt64), "m.onnx_data", &data);
  ASSERT_EQ(data.size(), onnx::kExternalAlignment + 8);
  EXPECT_EQ(data.substr(16, onnx::kExternalAlignment - 16),
            std::string(onnx::kExternalAlignment - 16, '\0'));
  EXPECT_EQ(data[onnx::kExternalAlignment], '\x07');
  auto entry = [](const std::string& key, const std::string& value) {
    onnx::ProtoWriter e;
    e.bytes(1, key);
    e.bytes(2, value);
    onnx::ProtoWriter w;
    w.bytes(13, e.data());
    return w.data();
  };
  const std::string expected = std::string(
                                   "\x0a\x01\x01\x10\x07\x42\x01"
                                   "b",
                                   8) +
                               entry("location", "m.onnx_data") + entry("offset", "4096") +
                               entry("length", "8") + std::string("\x70\x01", 2);
  EXPECT_EQ(b, expected);
}

Json tiny_bert(const std::string& type) {
  return {{"model_type", type},
          {"vocab_size", 50},
          {"hidden_size", 8},
          {"num_hidden_layers", 1},
          {"num_attention_heads", 2},
          {"intermediate_size", 16},
          {"max_position_embeddings", 40},
          {"num_labels", 3}};
}

TEST(OnnxExport, InputsAreThoseTheArchitectureReads) {
  // IR version 8 first (field 1 = 8), the opset, and token_type_ids only where read.
  const std::string bert = onnx_model_bytes(*create_classifier(tiny_bert("bert"), "bert"));
  const std::string roberta = onnx_model_bytes(*create_classifier(tiny_bert("roberta"), "roberta"));
  EXPECT_EQ(bert.substr(0, 2), std::string("\x08\x08", 2));
  for (const std::string* m : {&bert, &roberta}) {
    EXPECT_NE(m->find("input_ids"), std::string::npos);
    EXPECT_NE(m->find("attention_mask"), std::string::npos);
    EXPECT_NE(m->find("logits"), std::string::npos);
    EXPECT_NE(m->find("LayerNormalization"), std::string::npos);
  }
  EXPECT_NE(bert.find("token_type_ids"), std::string::npos);
  EXPECT_EQ(roberta.find("token_type_ids"), std::string::npos);
}

}  // namespace
}  // namespace cohex::model
