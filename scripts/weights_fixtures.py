#!/usr/bin/python3
"""The PyTorch side of the weight-file tests (run with Debian's python3-torch).

  weights_fixtures.py make FIXTURE OUT
      From a Hugging Face folder (the tiny DeBERTa of ../shared/fixtures/hf-tiny), writes with
      torch.save, as Transformers 4.27's save_pretrained would:
        OUT/sharded/  pytorch_model-0000k-of-0000n.bin (about a third of the bytes each) +
                      pytorch_model.bin.index.json
        OUT/fp16/     pytorch_model.bin with every floating tensor in float16
        OUT/bf16/     pytorch_model.bin with every floating tensor in bfloat16
      each with the fixture's config.json and tokenizer files; fp16/ and bf16/ also hold
      golden.json, the logits of the fixture's golden cases (FIXTURE/../<name>.golden.json) from
      scripts/hf_reference.py's restatement of Transformers 4.27 (proven against the real one by
      its `check`) loaded with those weights, upcast to float32 as from_pretrained does.
  weights_fixtures.py check EXPORT FIXTURE
      Loads EXPORT/pytorch_model.bin with torch.load(weights_only=True) and checks that it holds
      the fixture's state dict: the same keys in the same order, dtypes, shapes and values.
"""
import json
import shutil
import sys
from pathlib import Path

import torch


def copy_folder_files(src: Path, dst: Path):
    dst.mkdir(parents=True, exist_ok=True)
    for f in src.iterdir():
        if f.name not in ("pytorch_model.bin", "model.safetensors"):
            shutil.copy(f, dst / f.name)


def shard(state, n):
    """Transformers' shard_checkpoint with max_shard_size = a third of the total."""
    size = lambda t: t.numel() * t.element_size()
    limit = sum(size(t) for t in state.values()) // n + 1
    shards, block, block_size = [], {}, 0
    for k, t in state.items():
        if block and block_size + size(t) > limit:
            shards.append(block)
            block, block_size = {}, 0
        block[k] = t
        block_size += size(t)
    shards.append(block)
    return shards


def make(fixture: Path, out: Path):
    state = torch.load(fixture / "pytorch_model.bin", weights_only=True)
    d = out / "sharded"
    copy_folder_files(fixture, d)
    shards = shard(state, 3)
    weight_map = {}
    for i, s in enumerate(shards):
        name = f"pytorch_model-{i + 1:05d}-of-{len(shards):05d}.bin"
        torch.save(s, d / name)
        weight_map.update({k: name for k in s})
    total = sum(t.numel() * t.element_size() for t in state.values())
    index = {"metadata": {"total_size": total}, "weight_map": weight_map}
    (d / "pytorch_model.bin.index.json").write_text(json.dumps(index, indent=2, sort_keys=True) + "\n")
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import hf_reference
    golden = json.load(open(fixture.parent / f"{fixture.name}.golden.json"))
    for dtype, name in ((torch.float16, "fp16"), (torch.bfloat16, "bf16")):
        d = out / name
        copy_folder_files(fixture, d)
        torch.save({k: t.to(dtype) if t.is_floating_point() else t for k, t in state.items()},
                   d / "pytorch_model.bin")
        _, model = hf_reference.load_fixture(str(d))
        model.eval()
        with torch.no_grad():
            logits = [model(torch.tensor([c["input_ids"]]), torch.ones(1, len(c["input_ids"]),
                                                                        dtype=torch.long))[0].tolist()
                      for c in golden["cases"]]
        (d / "golden.json").write_text(json.dumps({"logits": logits}) + "\n")
    print(f"ok   {len(shards)} shards, fp16, bf16")


def check(export: Path, fixture: Path):
    got = torch.load(export / "pytorch_model.bin", weights_only=True)
    want = torch.load(fixture / "pytorch_model.bin", weights_only=True)
    failures = []
    if list(got) != list(want):
        failures.append(f"keys differ:\n  got  {list(got)}\n  want {list(want)}")
    for k, t in want.items():
        if k not in got:
            continue
        g = got[k]
        if g.dtype != t.dtype or g.shape != t.shape or not torch.equal(g, t):
            failures.append(f"{k}: got {g.dtype} {tuple(g.shape)}, want {t.dtype} {tuple(t.shape)}")
    for f in failures:
        print("FAIL", f)
    if not failures:
        print(f"ok   {len(got)} tensors, the fixture's keys in its order, equal values")
    return 1 if failures else 0


if __name__ == "__main__":
    if len(sys.argv) != 4 or sys.argv[1] not in ("make", "check"):
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    if sys.argv[1] == "make":
        make(Path(sys.argv[2]), Path(sys.argv[3]))
    else:
        sys.exit(check(Path(sys.argv[2]), Path(sys.argv[3])))
