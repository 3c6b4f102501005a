#include "model/roberta.h"

#include "core/error.h"

namespace cohex::model {
namespace nn = torch::nn;

namespace {

// The "roberta" container: embeddings and encoder (add_pooling_layer=False).
class RobertaBodyImpl : public nn::Module {
 public:
  explicit RobertaBodyImpl(const BertConfig& c) {
    embeddings = register_module("embeddings", BertEmbeddings(c));
    encoder = register_module("encoder", BertEncoder(c));
  }
  BertEmbeddings embeddings{nullptr};
  BertEncoder encoder{nullptr};
};
TORCH_MODULE(RobertaBody);

}  // namespace

torch::Tensor roberta_position_ids(const torch::Tensor& input_ids, int64_t padding_idx) {
  auto mask = input_ids.ne(padding_idx).to(torch::kInt64);
  return torch::cumsum(mask, /*dim=*/1) * mask + padding_idx;
}

RobertaForSequenceClassificationImpl::RobertaForSequenceClassificationImpl(BertConfig config)
    : config_(std::move(config)) {
  auto body = register_module("roberta", RobertaBody(config_));
  embeddings_ = body->embeddings;
  encoder_ = body->encoder;
  // RobertaClassificationHead: classifier.dense, classifier.dropout, classifier.out_proj.
  auto head =
      register_module("classifier", std::make_shared<nn::Module>("RobertaClassificationHead"));
  dense_ = head->register_module("dense", Linear(config_.hidden_size, config_.hidden_size));
  dropout_ = head->register_module(
      "dropout", nn::Dropout(config_.classifier_dropout.value_or(config_.hidden_dropout_prob)));
  out_proj_ = head->register_module(
      "out_proj",
      Linear(config_.hidden_size, static_cast<int64_t>(config_.common.id2label.size())));
  init_bert_weights(*this, config_.common.initializer_range);
}

torch::Tensor RobertaForSequenceClassificationImpl::encode(const Batch& batch) {
  return run(batch, /*first_token_only=*/false);
}

torch::Tensor RobertaForSequenceClassificationImpl::encode_for_head(const Batch& batch) {
  return run(batch, /*first_token_only=*/!is_training());
}

torch::Tensor RobertaForSequenceClassificationImpl::run(const Batch& batch, bool first_token_only) {
  const auto& ids = batch.input_ids;  // [batch, seq]
  // Position ids reach padding_idx + seq, which must be a row of position_embeddings.
  const int64_t limit = config_.max_position_embeddings - config_.pad_token_id - 1;
  if (ids.size(1) > limit) {
    throw UserError("input of " + std::to_string(ids.size(1)) + " tokens exceeds the " +
                    std::to_string(limit) +
                    " positions of this RoBERTa model (use a smaller max length)");
  }
  auto positions = roberta_position_ids(ids, config_.pad_token_id);
  auto types = torch::zeros_like(ids);
  auto mask = batch.attention_mask.defined() ? batch.attention_mask : torch::ones_like(ids);
  return encoder_->forward(embeddings_(ids, types, positions), mask, first_token_only);
}

torch::Tensor RobertaForSequenceClassificationImpl::classify(const torch::Tensor& hidden) {
  auto x = dropout_(hidden.select(/*dim=*/1, /*index=*/0));  // the <s> token, [batch, hidden]
  x = dropout_(torch::tanh(dense_(x)));
  return out_proj_(x);
}

SequenceClassifier make_roberta(const Json& config, const std::string& source) {
  return std::make_shared<RobertaForSequenceClassificationImpl>(
      parse_bert_config(config, source, /*roberta=*/true));
}

}  // namespace cohex::model
