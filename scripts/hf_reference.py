#!/usr/bin/python3
"""The Hugging Face reference for `cohex bench`, in PyTorch, without Transformers.

Transformers is not in Debian's archive and PyPI cannot be reached here, so this file restates,
op for op, what the authors ran: transformers 4.27 `DebertaV2ForSequenceClassification`
(modeling_deberta_v2.py: the bmm-based disentangled attention that projects and multiplies all
2 x position_buckets relative positions in every layer and `.repeat`s them over the batch,
XSoftmax, StableDropout, ContextPooler) and one Trainer 4.28 training step (LabelSmoother loss,
backward, clip_grad_norm_, the default `adamw_hf` optimiser = transformers.AdamW, linear
schedule, model.zero_grad()).

It proves itself against the golden fixture made with the real Transformers 4.27:

    /usr/bin/python3 scripts/hf_reference.py check \
        ../shared/fixtures/hf-tiny/deberta-v3-tiny.golden.json --cohex build/cohex

compares the 15 cases' logits, the padded batch and the 6-step training trajectory (loss,
gradient norm, learning rate, logits after training) with the fixture's tolerance, and exits 1
on any difference. (Token ids of the training examples come from `cohex tokenize`, whose ids are
golden-tested against Hugging Face's tokenizer.) Then

    /usr/bin/python3 scripts/hf_reference.py bench --arch deberta-v3-base --batch 8 --seq 128

times the reference step on random weights and prints the same JSON fields as
`cohex bench --json`. scripts/bench_compare.sh runs both and prints the ratios.
Needs Debian's python3-torch (the same LibTorch 1.13 that cohex links).

It also restates transformers 4.27 `DebertaV2ForMaskedLM` (the DeBERTa-v2 encoder above, with
embedding_size / embed_proj and inputs_embeds, plus cls.predictions: dense -> hidden_act ->
LayerNorm -> decoder tied to the word embeddings, + bias) for the masked-LM golden test
(model/deberta_v2_mlm_golden_test.cpp), which makes the fixture and its golden file in a
temporary folder each time it runs:

    /usr/bin/python3 scripts/hf_reference.py mlm-fixture --out DIR/deberta-v2-mlm-tiny
    /usr/bin/python3 scripts/hf_reference.py mlm-golden --model DIR/deberta-v2-mlm-tiny \
        --out DIR/deberta-v2-mlm-tiny.golden.json

(random weights, seed 0; the encoder part is the one `check` proves against Transformers; the
head is restated from modeling_deberta_v2.py 4.27, not run against Transformers, which is not
available here).
"""

import argparse
import json
import math
import os
import resource
import subprocess
import sys
import time

import torch
from torch import nn
from torch.nn import functional as F

# ---- the model: transformers 4.27 modeling_deberta_v2.py ----------------------------------


def make_log_bucket_position(relative_pos, bucket_size, max_position):
    sign = torch.sign(relative_pos)
    mid = bucket_size // 2
    abs_pos = torch.where(
        (relative_pos < mid) & (relative_pos > -mid),
        torch.tensor(mid - 1).type_as(relative_pos),
        torch.abs(relative_pos),
    )
    log_pos = (
        torch.ceil(torch.log(abs_pos / mid) / torch.log(torch.tensor((max_position - 1) / mid)) * (mid - 1))
        + mid
    )
    return torch.where(abs_pos <= mid, relative_pos.type_as(log_pos), log_pos * sign)


def build_relative_position(query_size, key_size, bucket_size=-1, max_position=-1):
    q_ids = torch.arange(0, query_size)
    k_ids = torch.arange(0, key_size)
    rel_pos_ids = q_ids[:, None] - k_ids[None, :]
    if bucket_size > 0 and max_position > 0:
        rel_pos_ids = make_log_bucket_position(rel_pos_ids, bucket_size, max_position)
    rel_pos_ids = rel_pos_ids.to(torch.long)
    rel_pos_ids = rel_pos_ids[:query_size, :]
    return rel_pos_ids.unsqueeze(0)


class XSoftmax(torch.autograd.Function):
    @staticmethod
    def forward(ctx, input, mask, dim):
        ctx.dim = dim
        rmask = ~(mask.to(torch.bool))
        output = input.masked_fill(rmask, torch.tensor(torch.finfo(input.dtype).min))
        output = torch.softmax(output, ctx.dim)
        output.masked_fill_(rmask, 0)
        ctx.save_for_backward(output)
        return output

    @staticmethod
    def backward(ctx, grad_output):
        (output,) = ctx.saved_tensors
        inputGrad = torch._softmax_backward_data(grad_output, output, ctx.dim, output.dtype)
        return inputGrad, None, None


class StableDropout(nn.Module):
    def __init__(self, p):
        super().__init__()
        self.p = p

    def forward(self, x):
        # Dropout as the reference's XDropout: same distribution as F.dropout.
        if self.training and self.p > 0:
            return F.dropout(x, self.p, True)
        return x


def act(name):
    return {"gelu": F.gelu, "relu": F.relu, "tanh": torch.tanh}[name]


class Embeddings(nn.Module):
    def __init__(self, c):
        super().__init__()
        assert c.get("type_vocab_size", 0) == 0, "the reference here covers models without token types only"
        self.embedding_size = c.get("embedding_size", c["hidden_size"])
        self.word_embeddings = nn.Embedding(c["vocab_size"], self.embedding_size, padding_idx=c.get("pad_token_id", 0))
        self.position_biased_input = c.get("position_biased_input", True)
        if self.position_biased_input:
            self.position_embeddings = nn.Embedding(c["max_position_embeddings"], self.embedding_size)
        if self.embedding_size != c["hidden_size"]:
            self.embed_proj = nn.Linear(self.embedding_size, c["hidden_size"], bias=False)
        self.LayerNorm = nn.LayerNorm(c["hidden_size"], c["layer_norm_eps"])
        self.dropout = StableDropout(c["hidden_dropout_prob"])

    def forward(self, input_ids, mask, inputs_embeds=None):
        # inputs_embeds replaces only the lookup (the reference then adds into it in place).
        emb = self.word_embeddings(input_ids) if inputs_embeds is None else inputs_embeds
        if self.position_biased_input:
            emb = emb + self.position_embeddings(torch.arange(emb.size(1))[None, :])
        if hasattr(self, "embed_proj"):
            emb = self.embed_proj(emb)
        emb = self.LayerNorm(emb)
        emb = emb * mask.unsqueeze(2).to(emb.dtype)
        return self.dropout(emb)


class DisentangledSelfAttention(nn.Module):
    def __init__(self, c):
        super().__init__()
        h = c["hidden_size"]
        self.num_attention_heads = c["num_attention_heads"]
        self.attention_head_size = h // self.num_attention_heads
        self.query_proj = nn.Linear(h, h)
        self.key_proj = nn.Linear(h, h)
        self.value_proj = nn.Linear(h, h)
        self.share_att_key = c.get("share_att_key", False)
        pat = c.get("pos_att_type", [])
        self.pos_att_type = pat.split("|") if isinstance(pat, str) else pat
        self.position_buckets = c.get("position_buckets", -1)
        mrp = c.get("max_relative_positions", -1)
        self.max_relative_positions = mrp if mrp >= 1 else c["max_position_embeddings"]
        self.pos_ebd_size = self.position_buckets if self.position_buckets > 0 else self.max_relative_positions
        assert self.share_att_key, "the reference here covers DeBERTa-v3's shared key only"
        self.pos_dropout = StableDropout(c["hidden_dropout_prob"])
        self.dropout = StableDropout(c["attention_probs_dropout_prob"])

    def transpose_for_scores(self, x, attention_heads):
        new_x_shape = x.size()[:-1] + (attention_heads, -1)
        x = x.view(new_x_shape)
        return x.permute(0, 2, 1, 3).contiguous().view(-1, x.size(1), x.size(-1))

    def forward(self, hidden_states, attention_mask, relative_pos, rel_embeddings):
        query_layer = self.transpose_for_scores(self.query_proj(hidden_states), self.num_attention_heads)
        key_layer = self.transpose_for_scores(self.key_proj(hidden_states), self.num_attention_heads)
        value_layer = self.transpose_for_scores(self.value_proj(hidden_states), self.num_attention_heads)
        scale_factor = 1 + ("c2p" in self.pos_att_type) + ("p2c" in self.pos_att_type)
        scale = torch.sqrt(torch.tensor(query_layer.size(-1), dtype=torch.float) * scale_factor)
        attention_scores = torch.bmm(query_layer, key_layer.transpose(-1, -2) / scale.to(dtype=query_layer.dtype))
        rel_embeddings = self.pos_dropout(rel_embeddings)
        rel_att = self.disentangled_attention_bias(query_layer, key_layer, relative_pos, rel_embeddings, scale_factor)
        attention_scores = attention_scores + rel_att
        attention_scores = attention_scores.view(
            -1, self.num_attention_heads, attention_scores.size(-2), attention_scores.size(-1)
        )
        attention_probs = XSoftmax.apply(attention_scores, attention_mask, -1)
        attention_probs = self.dropout(attention_probs)
        context_layer = torch.bmm(
            attention_probs.view(-1, attention_probs.size(-2), attention_probs.size(-1)), value_layer
        )
        context_layer = (
            context_layer.view(-1, self.num_attention_heads, context_layer.size(-2), context_layer.size(-1))
            .permute(0, 2, 1, 3)
            .contiguous()
        )
        return context_layer.view(context_layer.size()[:-2] + (-1,))

    def disentangled_attention_bias(self, query_layer, key_layer, relative_pos, rel_embeddings, scale_factor):
        relative_pos = relative_pos.unsqueeze(1)  # [1, 1, q, k]
        att_span = self.pos_ebd_size
        rel_embeddings = rel_embeddings[0 : att_span * 2, :].unsqueeze(0)
        n = self.num_attention_heads
        pos_query_layer = self.transpose_for_scores(self.query_proj(rel_embeddings), n).repeat(
            query_layer.size(0) // n, 1, 1
        )
        pos_key_layer = self.transpose_for_scores(self.key_proj(rel_embeddings), n).repeat(
            query_layer.size(0) // n, 1, 1
        )
        score = 0
        if "c2p" in self.pos_att_type:
            scale = torch.sqrt(torch.tensor(pos_key_layer.size(-1), dtype=torch.float) * scale_factor)
            c2p_att = torch.bmm(query_layer, pos_key_layer.transpose(-1, -2))
            c2p_pos = torch.clamp(relative_pos + att_span, 0, att_span * 2 - 1)
            c2p_att = torch.gather(
                c2p_att,
                dim=-1,
                index=c2p_pos.squeeze(0).expand([query_layer.size(0), query_layer.size(1), relative_pos.size(-1)]),
            )
            score += c2p_att / scale.to(dtype=c2p_att.dtype)
        if "p2c" in self.pos_att_type:
            scale = torch.sqrt(torch.tensor(pos_query_layer.size(-1), dtype=torch.float) * scale_factor)
            p2c_pos = torch.clamp(-relative_pos + att_span, 0, att_span * 2 - 1)
            p2c_att = torch.bmm(key_layer, pos_query_layer.transpose(-1, -2))
            p2c_att = torch.gather(
                p2c_att,
                dim=-1,
                index=p2c_pos.squeeze(0).expand([query_layer.size(0), key_layer.size(-2), key_layer.size(-2)]),
            ).transpose(-1, -2)
            score += p2c_att / scale.to(dtype=p2c_att.dtype)
        return score


class Output(nn.Module):  # DebertaV2SelfOutput and DebertaV2Output
    def __init__(self, c, in_features):
        super().__init__()
        self.dense = nn.Linear(in_features, c["hidden_size"])
        self.LayerNorm = nn.LayerNorm(c["hidden_size"], c["layer_norm_eps"])
        self.dropout = StableDropout(c["hidden_dropout_prob"])

    def forward(self, hidden_states, input_tensor):
        return self.LayerNorm(self.dropout(self.dense(hidden_states)) + input_tensor)


class Attention(nn.Module):
    def __init__(self, c):
        super().__init__()
        self.self = DisentangledSelfAttention(c)
        self.output = Output(c, c["hidden_size"])


class Intermediate(nn.Module):
    def __init__(self, c):
        super().__init__()
        self.dense = nn.Linear(c["hidden_size"], c["intermediate_size"])
        self.act = act(c["hidden_act"])


class Layer(nn.Module):
    def __init__(self, c):
        super().__init__()
        self.attention = Attention(c)
        self.intermediate = Intermediate(c)
        self.output = Output(c, c["intermediate_size"])

    def forward(self, hidden_states, attention_mask, relative_pos, rel_embeddings):
        self_output = self.attention.self(hidden_states, attention_mask, relative_pos, rel_embeddings)
        attention_output = self.attention.output(self_output, hidden_states)
        intermediate_output = self.intermediate.act(self.intermediate.dense(attention_output))
        return self.output(intermediate_output, attention_output)


class Encoder(nn.Module):
    def __init__(self, c):
        super().__init__()
        self.layer = nn.ModuleList([Layer(c) for _ in range(c["num_hidden_layers"])])
        self.position_buckets = c.get("position_buckets", -1)
        mrp = c.get("max_relative_positions", -1)
        self.max_relative_positions = mrp if mrp >= 1 else c["max_position_embeddings"]
        pos_ebd_size = self.position_buckets if self.position_buckets > 0 else self.max_relative_positions
        self.rel_embeddings = nn.Embedding(pos_ebd_size * 2, c["hidden_size"])
        self.norm_rel_ebd = [x.strip() for x in c.get("norm_rel_ebd", "none").lower().split("|")]
        if "layer_norm" in self.norm_rel_ebd:
            self.LayerNorm = nn.LayerNorm(c["hidden_size"], c["layer_norm_eps"], elementwise_affine=True)

    def forward(self, hidden_states, attention_mask):
        # get_attention_mask: [b, k] -> [b, 1, q, k]
        extended = attention_mask.unsqueeze(1).unsqueeze(2)
        extended = extended * extended.squeeze(-2).unsqueeze(-1)
        relative_pos = build_relative_position(
            hidden_states.size(-2), hidden_states.size(-2), self.position_buckets, self.max_relative_positions
        )
        rel_embeddings = self.rel_embeddings.weight
        if "layer_norm" in self.norm_rel_ebd:
            rel_embeddings = self.LayerNorm(rel_embeddings)
        for layer_module in self.layer:
            hidden_states = layer_module(hidden_states, extended, relative_pos, rel_embeddings)
        return hidden_states


class DebertaV2Model(nn.Module):
    def __init__(self, c):
        super().__init__()
        self.embeddings = Embeddings(c)
        self.encoder = Encoder(c)


class ContextPooler(nn.Module):
    def __init__(self, c):
        super().__init__()
        self.dense = nn.Linear(c.get("pooler_hidden_size", c["hidden_size"]), c.get("pooler_hidden_size", c["hidden_size"]))
        self.dropout = StableDropout(c.get("pooler_dropout", 0))
        self.act = act(c.get("pooler_hidden_act", "gelu"))

    def forward(self, hidden_states):
        return self.act(self.dense(self.dropout(hidden_states[:, 0])))


class DebertaV2ForSequenceClassification(nn.Module):
    def __init__(self, c):
        super().__init__()
        self.deberta = DebertaV2Model(c)
        self.pooler = ContextPooler(c)
        self.classifier = nn.Linear(c.get("pooler_hidden_size", c["hidden_size"]), len(c["id2label"]))
        drop = c.get("cls_dropout")
        self.dropout = StableDropout(c["hidden_dropout_prob"] if drop is None else drop)

    def forward(self, input_ids, attention_mask):
        h = self.deberta.embeddings(input_ids, attention_mask)
        h = self.deberta.encoder(h, attention_mask)
        return self.classifier(self.dropout(self.pooler(h)))


class PredictionHeadTransform(nn.Module):  # DebertaV2PredictionHeadTransform
    def __init__(self, c):
        super().__init__()
        self.embedding_size = c.get("embedding_size", c["hidden_size"])
        self.dense = nn.Linear(c["hidden_size"], self.embedding_size)
        self.transform_act_fn = act(c["hidden_act"])
        self.LayerNorm = nn.LayerNorm(self.embedding_size, eps=c["layer_norm_eps"])

    def forward(self, hidden_states):
        return self.LayerNorm(self.transform_act_fn(self.dense(hidden_states)))


class LMPredictionHead(nn.Module):  # DebertaV2LMPredictionHead
    def __init__(self, c):
        super().__init__()
        self.transform = PredictionHeadTransform(c)
        self.decoder = nn.Linear(self.transform.embedding_size, c["vocab_size"], bias=False)
        self.bias = nn.Parameter(torch.zeros(c["vocab_size"]))
        self.decoder.bias = self.bias

    def forward(self, hidden_states):
        return self.decoder(self.transform(hidden_states))


class OnlyMLMHead(nn.Module):  # DebertaV2OnlyMLMHead
    def __init__(self, c):
        super().__init__()
        self.predictions = LMPredictionHead(c)

    def forward(self, sequence_output):
        return self.predictions(sequence_output)


class DebertaV2ForMaskedLM(nn.Module):
    def __init__(self, c):
        super().__init__()
        assert c.get("tie_word_embeddings", True), "the reference here covers tied decoders only"
        self.deberta = DebertaV2Model(c)
        self.cls = OnlyMLMHead(c)
        # PreTrainedModel.tie_weights (_tie_or_clone_weights): the decoder's weight is the table.
        self.cls.predictions.decoder.weight = self.deberta.embeddings.word_embeddings.weight

    def forward(self, input_ids, attention_mask, inputs_embeds=None):
        h = self.deberta.embeddings(input_ids, attention_mask, inputs_embeds)
        h = self.deberta.encoder(h, attention_mask)
        return self.cls(h)


# ---- the Trainer step: transformers 4.28 Trainer, LabelSmoother, AdamW (adamw_hf) ----------


def label_smoothed_loss(logits, labels, epsilon):
    log_probs = -F.log_softmax(logits, dim=-1)
    nll_loss = log_probs.gather(dim=-1, index=labels.unsqueeze(-1))
    smoothed_loss = log_probs.sum(dim=-1, keepdim=True, dtype=torch.float32)
    nll_loss = nll_loss.mean()
    smoothed_loss = smoothed_loss.mean() / log_probs.shape[-1]
    return (1 - epsilon) * nll_loss + epsilon * smoothed_loss


class AdamW(torch.optim.Optimizer):
    """transformers.optimization.AdamW (the Trainer's default optim "adamw_hf" in 4.28)."""

    def __init__(self, params, lr, betas=(0.9, 0.999), eps=1e-8, weight_decay=0.0):
        super().__init__(params, dict(lr=lr, betas=betas, eps=eps, weight_decay=weight_decay))

    @torch.no_grad()
    def step(self):
        for group in self.param_groups:
            for p in group["params"]:
                if p.grad is None:
                    continue
                grad = p.grad
                state = self.state[p]
                if len(state) == 0:
                    state["step"] = 0
                    state["exp_avg"] = torch.zeros_like(p)
                    state["exp_avg_sq"] = torch.zeros_like(p)
                exp_avg, exp_avg_sq = state["exp_avg"], state["exp_avg_sq"]
                beta1, beta2 = group["betas"]
                state["step"] += 1
                exp_avg.mul_(beta1).add_(grad, alpha=(1.0 - beta1))
                exp_avg_sq.mul_(beta2).addcmul_(grad, grad, value=1.0 - beta2)
                denom = exp_avg_sq.sqrt().add_(group["eps"])
                step_size = group["lr"]
                bias_correction1 = 1.0 - beta1 ** state["step"]
                bias_correction2 = 1.0 - beta2 ** state["step"]
                step_size = step_size * math.sqrt(bias_correction2) / bias_correction1
                p.addcdiv_(exp_avg, denom, value=-step_size)
                if group["weight_decay"] > 0.0:
                    p.add_(p, alpha=(-group["lr"] * group["weight_decay"]))


def make_optimizer(model, lr, weight_decay, betas=(0.9, 0.999), eps=1e-8):
    # Trainer.create_optimizer: no decay for biases and LayerNorm weights.
    decay, no_decay = [], []
    for name, p in model.named_parameters():
        (no_decay if name.endswith("bias") or "LayerNorm" in name else decay).append(p)
    return AdamW(
        [{"params": decay, "weight_decay": weight_decay}, {"params": no_decay, "weight_decay": 0.0}],
        lr=lr,
        betas=betas,
        eps=eps,
    )


def set_lr(optimizer, lr):
    for g in optimizer.param_groups:
        g["lr"] = lr


def train_step(model, optimizer, input_ids, mask, labels, smoothing, max_grad_norm):
    """Trainer.training_step + the clip/step/zero_grad of Trainer._inner_training_loop."""
    model.train()
    loss = label_smoothed_loss(model(input_ids, mask), labels, smoothing)
    loss.backward()
    grad_norm = torch.nn.utils.clip_grad_norm_(model.parameters(), max_grad_norm)
    optimizer.step()
    model.zero_grad()
    return loss.detach(), grad_norm


# ---- check: against the golden fixture --------------------------------------------------


def load_fixture(model_dir):
    config = json.load(open(os.path.join(model_dir, "config.json")))
    model = DebertaV2ForSequenceClassification(config)
    state = torch.load(os.path.join(model_dir, "pytorch_model.bin"), map_location="cpu")
    missing, unexpected = model.load_state_dict(state, strict=False)
    # position_ids is a buffer of the reference that this restatement computes on the fly.
    unexpected = [k for k in unexpected if not k.endswith("position_ids")]
    if missing or unexpected:
        sys.exit(f"{model_dir}: missing {missing}, unexpected {unexpected}")
    return config, model


def cmd_check(args):
    golden = json.load(open(args.golden))
    model_dir = os.path.join(os.path.dirname(os.path.abspath(args.golden)), golden["model_dir"])
    config, model = load_fixture(model_dir)
    model.eval()
    worst = {}

    def note(what, got, want):
        d = (torch.tensor(got, dtype=torch.float64) - torch.tensor(want, dtype=torch.float64)).abs().max().item()
        worst[what] = max(worst.get(what, 0.0), d)

    with torch.no_grad():
        for case in golden["cases"]:
            ids = torch.tensor([case["input_ids"]])
            note("cases.logits", model(ids, torch.ones_like(ids))[0].tolist(), case["logits"])
        pb = golden["padded_batch"]
        note("padded_batch.logits",
             model(torch.tensor(pb["input_ids"]), torch.tensor(pb["attention_mask"])).tolist(), pb["logits"])

    # The training trajectory: examples in file order, batches of batch_size, linear decay.
    t = golden["training"]
    pairs = "".join(json.dumps({"premise": e["premise"], "hypothesis": e["hypothesis"]}) + "\n" for e in t["examples"])
    out = subprocess.run([args.cohex, "-q", "tokenize", "--model", model_dir, "--input", "/dev/stdin"],
                         input=pairs, capture_output=True, text=True, check=True).stdout
    encoded = [json.loads(line)["input_ids"] for line in out.splitlines()]
    label2id = {v: int(k) for k, v in config["id2label"].items()}
    names = {"E": "entailment", "N": "neutral", "C": "contradiction"}
    labels = [label2id[names[e["label"]]] for e in t["examples"]]
    optimizer = make_optimizer(model, t["learning_rate"], t["weight_decay"], tuple(t["adam_betas"]), t["adam_eps"])
    bs = t["batch_size"]
    total = len(t["trajectory"])
    for step, want in enumerate(t["trajectory"]):
        rows = list(range(step * bs, step * bs + bs))
        longest = max(len(encoded[i]) for i in rows)
        ids = torch.tensor([encoded[i] + [config.get("pad_token_id", 0)] * (longest - len(encoded[i])) for i in rows])
        mask = torch.tensor([[1] * len(encoded[i]) + [0] * (longest - len(encoded[i])) for i in rows])
        lr = t["learning_rate"] * (total - step) / total
        set_lr(optimizer, lr)
        loss, norm = train_step(model, optimizer, ids, mask, torch.tensor([labels[i] for i in rows]),
                                t["label_smoothing"], t["max_grad_norm"])
        note("training.loss", [loss.item()], [want["loss"]])
        note("training.grad_norm", [norm.item()], [want["grad_norm"]])
        note("training.lr", [lr], [want["lr"]])
    model.eval()
    with torch.no_grad():
        for i, case in enumerate(golden["cases"][:4]):
            ids = torch.tensor([case["input_ids"]])
            note("training.logits_after", model(ids, torch.ones_like(ids))[0].tolist(), t["logits_after_on_cases_0_3"][i])
    atol = {k: (t["atol"] if k.startswith("training") else golden["atol"]) for k in worst}
    ok = True
    for k, d in worst.items():
        good = d <= atol[k]
        ok &= good
        print(f"{'ok  ' if good else 'FAIL'} {k}: max |difference| {d:.2e} (tolerance {atol[k]:g})")
    sys.exit(0 if ok else 1)


# ---- the masked-LM fixture and its golden file -------------------------------------------

MLM_FIXTURE_CONFIG = {
    # DeBERTa-v3's layout (log-bucketed relative positions, shared keys, no absolute positions or
    # token types) in tiny sizes, with embedding_size != hidden_size so that embed_proj and the
    # head's dense (hidden -> embedding) are exercised; vocabulary size of hf-tiny/deberta-v3-tiny.
    "architectures": ["DebertaV2ForMaskedLM"], "model_type": "deberta-v2", "vocab_size": 407,
    "hidden_size": 32, "embedding_size": 16, "num_hidden_layers": 2, "num_attention_heads": 2,
    "intermediate_size": 64, "hidden_act": "gelu", "hidden_dropout_prob": 0.1,
    "attention_probs_dropout_prob": 0.1, "max_position_embeddings": 512, "type_vocab_size": 0,
    "initializer_range": 0.02, "layer_norm_eps": 1e-7, "relative_attention": True,
    "max_relative_positions": -1, "position_buckets": 16, "norm_rel_ebd": "layer_norm",
    "share_att_key": True, "pos_att_type": ["p2c", "c2p"], "position_biased_input": False,
    "pad_token_id": 0,
}

# Three rows: full length 12 (beyond position_buckets / 2, so log buckets are used), right-padded
# to 12, left-padded to 12 (pad id 0).
MLM_INPUT_IDS = [
    [1, 17, 250, 33, 406, 5, 98, 121, 7, 300, 64, 2],
    [1, 45, 3, 199, 88, 12, 2, 0, 0, 0, 0, 0],
    [0, 0, 0, 0, 0, 0, 0, 1, 77, 311, 9, 2],
]
MLM_LOGIT_COLUMNS = 16  # the golden file keeps logits[..., :16] plus per-row summaries


def write_safetensors(path, tensors):
    """A minimal safetensors writer (F32, keys sorted, format "pt")."""
    header, blobs, offset = {"__metadata__": {"format": "pt"}}, [], 0
    for name in sorted(tensors):
        data = tensors[name].detach().to(torch.float32).contiguous().numpy().tobytes()
        header[name] = {"dtype": "F32", "shape": list(tensors[name].shape), "data_offsets": [offset, offset + len(data)]}
        blobs.append(data)
        offset += len(data)
    text = json.dumps(header, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 8)
    with open(path, "wb") as f:
        f.write(len(text).to_bytes(8, "little") + text + b"".join(blobs))


def read_safetensors(path):
    """A minimal safetensors reader (F32 tensors only)."""
    import numpy
    raw = open(path, "rb").read()
    n = int.from_bytes(raw[:8], "little")
    header = json.loads(raw[8:8 + n])
    out = {}
    for name, info in header.items():
        if name == "__metadata__":
            continue
        if info["dtype"] != "F32":
            sys.exit(f"{path}: {name}: dtype {info['dtype']} (this reader knows F32 only)")
        begin, end = info["data_offsets"]
        array = numpy.frombuffer(raw[8 + n + begin:8 + n + end], dtype="<f4").reshape(info["shape"])
        out[name] = torch.from_numpy(array.copy())
    return out


def load_mlm(model_dir):
    config = json.load(open(os.path.join(model_dir, "config.json")))
    model = DebertaV2ForMaskedLM(config)
    missing, unexpected = model.load_state_dict(read_safetensors(os.path.join(model_dir, "model.safetensors")),
                                                strict=False)
    unexpected = [k for k in unexpected if not k.endswith("position_ids")]
    if missing or unexpected:
        sys.exit(f"{model_dir}: missing {missing}, unexpected {unexpected}")
    return model.eval()


def cmd_mlm_fixture(args):
    """Random weights, larger than Hugging Face's init (std 0.02 would make every logit about
    equal), so that each term of the model moves the logits."""
    torch.manual_seed(args.seed)
    model = DebertaV2ForMaskedLM(MLM_FIXTURE_CONFIG)
    with torch.no_grad():
        for name, p in model.named_parameters():  # each tied tensor once
            if name.endswith("LayerNorm.weight"):
                p.copy_(1 + 0.1 * torch.randn_like(p))
            elif name == "cls.predictions.bias":
                p.copy_(0.5 * torch.randn_like(p))
            elif name.endswith("bias"):
                p.copy_(0.1 * torch.randn_like(p))
            elif "embeddings" in name:
                p.copy_(0.5 * torch.randn_like(p))
            else:  # Linear weights [out, in]
                p.copy_(torch.randn_like(p) / math.sqrt(p.shape[1]))
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "config.json"), "w") as f:
        f.write(json.dumps(MLM_FIXTURE_CONFIG, indent=2) + "\n")
    # state_dict() has every Hugging Face key, the tied duplicates included.
    write_safetensors(os.path.join(args.out, "model.safetensors"), model.state_dict())


def mlm_summary(logits, input_ids):
    """What the golden file keeps of logits [batch, seq, vocab]."""
    def r(t):  # 8 significant digits: far below the comparison tolerance, a smaller file
        return json.loads(json.dumps(t.tolist()), parse_float=lambda x: float(f"{float(x):.8g}"))
    return {
        "logits_head": r(logits[..., :MLM_LOGIT_COLUMNS]),
        "logsumexp": r(torch.logsumexp(logits, dim=-1)),
        "logit_of_input_id": r(logits.gather(-1, input_ids.unsqueeze(-1)).squeeze(-1)),
        "logits_0_3": r(logits[0, 3]),  # one full row
    }


def cmd_mlm_golden(args):
    model = load_mlm(args.model)
    ids = torch.tensor(MLM_INPUT_IDS)
    mask = (ids != 0).long()
    # inputs_embeds (the path DeBERTa-v3's embedding sharing uses): the first two rows' looked-up
    # embeddings, halved plus noise, on a 1/1024 grid so that JSON carries them exactly.
    torch.manual_seed(1)
    embeds = model.deberta.embeddings.word_embeddings(ids[:2]).detach()
    embeds = torch.round((0.5 * embeds + 0.1 * torch.randn_like(embeds)) * 1024) / 1024
    with torch.no_grad():
        golden = {
            "reference": "scripts/hf_reference.py: transformers 4.27 DebertaV2ForMaskedLM restated",
            "regenerate": "/usr/bin/python3 scripts/hf_reference.py mlm-golden --model "
                          "DIR/deberta-v2-mlm-tiny --out DIR/deberta-v2-mlm-tiny.golden.json",
            "model_dir": os.path.basename(os.path.normpath(args.model)),
            "atol": 1e-5,
            "logit_columns": MLM_LOGIT_COLUMNS,
            "input_ids": MLM_INPUT_IDS,
            "attention_mask": mask.tolist(),
            "ids": mlm_summary(model(ids, mask), ids),
            "inputs_embeds": embeds.tolist(),
            "embeds": mlm_summary(model(None, mask[:2], embeds), ids[:2]),
        }
    with open(args.out, "w") as f:
        f.write(json.dumps(golden) + "\n")


# ---- bench ----------------------------------------------------------------------------------

PRESETS = {
    "deberta-v3-base": (768, 12, 12, 3072),
    "deberta-v3-xsmall": (384, 12, 6, 1536),
    "tiny": (32, 2, 4, 64),
}


def preset_config(name):
    hidden, layers, heads, inter = PRESETS[name]
    return {"hidden_size": hidden, "num_hidden_layers": layers, "num_attention_heads": heads,
            "intermediate_size": inter, "hidden_act": "gelu", "hidden_dropout_prob": 0.1,
            "attention_probs_dropout_prob": 0.1, "max_position_embeddings": 512, "layer_norm_eps": 1e-7,
            "max_relative_positions": -1, "position_buckets": 256, "norm_rel_ebd": "layer_norm",
            "share_att_key": True, "pos_att_type": "p2c|c2p", "position_biased_input": False,
            "pad_token_id": 0, "pooler_hidden_size": hidden, "pooler_dropout": 0, "vocab_size": 128100 if name != "tiny" else 1000,
            "id2label": {"0": "entailment", "1": "neutral", "2": "contradiction"}}


def timed(steps, what, fn):
    fn()
    times = []
    for i in range(steps):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
        print(f"reference: {what} {i + 1}/{steps}: {times[-1]:.3f} s", file=sys.stderr)
    times.sort()
    n = len(times)
    return times[n // 2] if n % 2 else 0.5 * (times[n // 2 - 1] + times[n // 2])


def cmd_bench(args):
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    config = preset_config(args.arch)
    model = DebertaV2ForSequenceClassification(config)
    ids = torch.randint(5, config["vocab_size"], (args.batch, args.seq))
    mask = torch.ones_like(ids)
    labels = torch.randint(0, 3, (args.batch,))
    result = {"arch": args.arch, "batch": args.batch, "seq": args.seq, "threads": torch.get_num_threads(),
              "train_step_s": 0.0, "infer_batch_s": 0.0, "implementation": "hf-reference (transformers 4.27 restated)"}
    if args.mode in ("train", "both"):
        optimizer = make_optimizer(model, 5e-5, 0.01)
        result["train_step_s"] = timed(args.steps, "train step",
                                       lambda: train_step(model, optimizer, ids, mask, labels, 0.05, 1.0))
    if args.mode in ("infer", "both"):
        model.eval()
        with torch.no_grad():
            result["infer_batch_s"] = timed(args.steps, "inference batch", lambda: model(ids, mask))
    result["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    result["openblas_coretype"] = os.environ.get("OPENBLAS_CORETYPE", "")
    print(json.dumps(result))


def tokenize_split(cohex, tokenizer_dir, tsv, max_length):
    """Token ids of a split TSV, from `cohex tokenize` (golden-tested against HF's tokenizer)."""
    out = subprocess.run([cohex, "-q", "tokenize", "--model", tokenizer_dir, "--input", tsv,
                          "--max-length", str(max_length)], capture_output=True, text=True, check=True).stdout
    return [json.loads(line)["input_ids"] for line in out.splitlines()]


def cmd_infer(args):
    """Inference over a split the authors' way: every pair padded to the dataset's longest and one
    forward pass per pair (their script), and, for comparison, length-sorted batches padded per
    batch. Tokenisation is done once beforehand by `cohex tokenize` and is not timed."""
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    config = preset_config(args.arch)
    model = DebertaV2ForSequenceClassification(config)
    model.eval()
    encoded = tokenize_split(args.cohex, args.tokenizer, args.data, args.max_length)
    longest = max(len(e) for e in encoded)
    for extra in args.length_of:
        longest = max(longest, max(len(e) for e in tokenize_split(args.cohex, args.tokenizer, extra, args.max_length)))
    pad = config["pad_token_id"]

    def batch(rows, length):
        ids = torch.tensor([encoded[i] + [pad] * (length - len(encoded[i])) for i in rows])
        mask = torch.tensor([[1] * len(encoded[i]) + [0] * (length - len(encoded[i])) for i in rows])
        return ids, mask

    result = {"arch": args.arch, "threads": torch.get_num_threads(), "file": args.data, "rows": len(encoded),
              "global_length": longest, "implementation": "hf-reference (transformers 4.27 restated)",
              "policies": []}
    with torch.no_grad():
        for policy in args.policy.split(","):
            start = time.perf_counter()
            if policy == "one-at-a-time-global":
                for i in range(len(encoded)):
                    model(*batch([i], longest))
                    if (i + 1) % 32 == 0:
                        print(f"reference: {policy} {i + 1}/{len(encoded)}: {time.perf_counter() - start:.1f} s",
                              file=sys.stderr)
                forwards = len(encoded)
            elif policy == "batched":
                order = sorted(range(len(encoded)), key=lambda i: len(encoded[i]))
                chunks = [order[k:k + args.batch] for k in range(0, len(order), args.batch)]
                for rows in chunks:
                    model(*batch(rows, max(len(encoded[i]) for i in rows)))
                forwards = len(chunks)
            else:
                sys.exit(f"hf_reference: unknown --policy {policy} (one-at-a-time-global, batched)")
            seconds = time.perf_counter() - start
            print(f"reference: {policy}: {seconds:.1f} s", file=sys.stderr)
            result["policies"].append({"policy": policy, "seconds": seconds, "forwards": forwards})
    result["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    result["openblas_coretype"] = os.environ.get("OPENBLAS_CORETYPE", "")
    print(json.dumps(result))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    c = sub.add_parser("check", help="compare with a golden fixture made by Transformers 4.27")
    c.add_argument("golden", help="e.g. ../shared/fixtures/hf-tiny/deberta-v3-tiny.golden.json")
    c.add_argument("--cohex", default="build/cohex", help="the cohex binary (tokenises the training examples)")
    b = sub.add_parser("bench", help="time the reference training step and inference batch")
    b.add_argument("--arch", default="deberta-v3-base", choices=sorted(PRESETS))
    b.add_argument("--batch", type=int, default=8)
    b.add_argument("--seq", type=int, default=128)
    b.add_argument("--steps", type=int, default=3, help="timed steps per mode, after one warm-up")
    b.add_argument("--mode", default="both", choices=["train", "infer", "both"])
    b.add_argument("--threads", type=int, default=os.cpu_count(), help="torch intra-op threads")
    i = sub.add_parser("infer", help="time inference over a split TSV, one pair at a time padded to the "
                       "dataset's longest (the authors' script) and batched")
    i.add_argument("data", help="a split TSV, e.g. ../shared/coexp/preprocessed/test.csv")
    i.add_argument("--tokenizer", required=True, help="a Hugging Face folder whose tokenizer `cohex tokenize` loads")
    i.add_argument("--length-of", action="append", default=[],
                   help="another split whose longest pair counts for the global padding (repeatable)")
    i.add_argument("--arch", default="deberta-v3-base", choices=sorted(PRESETS))
    i.add_argument("--policy", default="one-at-a-time-global,batched",
                   help="comma-separated: one-at-a-time-global, batched")
    i.add_argument("--batch", type=int, default=32, help="pairs per forward pass of the batched policy")
    i.add_argument("--max-length", type=int, default=512, help="truncation, as `cohex tokenize --max-length`")
    i.add_argument("--threads", type=int, default=os.cpu_count(), help="torch intra-op threads")
    i.add_argument("--cohex", default="build/cohex", help="the cohex binary (tokenises the split)")
    f = sub.add_parser("mlm-fixture", help="write the tiny random DebertaV2ForMaskedLM folder "
                       "(config.json, model.safetensors)")
    f.add_argument("--out", required=True, help="e.g. DIR/deberta-v2-mlm-tiny (a new folder)")
    f.add_argument("--seed", type=int, default=0)
    g = sub.add_parser("mlm-golden", help="write the reference masked-LM logits of a model folder")
    g.add_argument("--model", required=True, help="a DebertaV2ForMaskedLM folder (config.json, model.safetensors)")
    g.add_argument("--out", required=True, help="the golden JSON file")
    args = parser.parse_args()
    {"check": cmd_check, "bench": cmd_bench, "infer": cmd_infer, "mlm-fixture": cmd_mlm_fixture,
     "mlm-golden": cmd_mlm_golden}[args.command](args)


if __name__ == "__main__":
    main()
