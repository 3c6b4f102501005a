// parse_pytorch_bin (model/pytorch_bin.h): a bounds-checked zip reader and a weights-only pickle
// machine for torch.save's state dicts. Nothing read is ever called or imported: a GLOBAL is
// looked up in a fixed table, and REDUCE applies only the table's three builders.

#include <fmt/format.h>

#include <cstring>
#include <limits>
#include <map>
#include <memory>

#include "core/error.h"
#include "model/pytorch_bin.h"

namespace cohex::model {
namespace {

uint64_t le(const std::string& b, uint64_t at, int n) {
  uint64_t v = 0;
  for (int i = 0; i < n; ++i) {
    v |= static_cast<uint64_t>(static_cast<unsigned char>(b[at + i])) << (8 * i);
  }
  return v;
}

// The stored entries of a zip: name -> [begin, end) of the data in the file.
struct ZipIndex {
  std::map<std::string, std::pair<uint64_t, uint64_t>> entries;
};

ZipIndex read_zip(const std::string& z, const std::string& source) {
  auto fail = [&](const std::string& what) {
    throw UserError(source + ": not a readable PyTorch zip checkpoint (" + what + ")");
  };
  auto need = [&](uint64_t at, uint64_t n, const char* what) {
    if (at > z.size() || n > z.size() - at) fail(std::string(what) + " lies beyond the file");
  };
  if (z.size() < 22) fail("too short for a zip");
  // The end-of-central-directory record: within the last 22 + 65535 bytes (its comment).
  const uint64_t low = z.size() > 22 + 65535 ? z.size() - 22 - 65535 : 0;
  uint64_t eocd = z.size() - 22;
  while (le(z, eocd, 4) != 0x06054b50) {
    if (eocd == low) fail("no end-of-central-directory record");
    --eocd;
  }
  uint64_t count = le(z, eocd + 10, 2), cd_size = le(z, eocd + 12, 4), cd = le(z, eocd + 16, 4);
  if (count == 0xFFFF || cd_size == 0xFFFFFFFF || cd == 0xFFFFFFFF) {
    // zip64: the locator sits just before the end record and points at the zip64 end record.
    if (eocd < 20 || le(z, eocd - 20, 4) != 0x07064b50) fail("zip64 locator missing");
    const uint64_t rec = le(z, eocd - 20 + 8, 8);
    need(rec, 56, "zip64 end record");
    if (le(z, rec, 4) != 0x06064b50) fail("bad zip64 end record");
    count = le(z, rec + 32, 8);
    cd_size = le(z, rec + 40, 8);
    cd = le(z, rec + 48, 8);
  }
  need(cd, cd_size, "central directory");
  ZipIndex index;
  uint64_t at = cd;
  for (uint64_t i = 0; i < count; ++i) {
    need(at, 46, "central directory entry");
    if (le(z, at, 4) != 0x02014b50) fail("bad central directory entry");
    const uint64_t method = le(z, at + 10, 2);
    uint64_t size = le(z, at + 24, 4), usize = le(z, at + 20, 4);
    const uint64_t name_len = le(z, at + 28, 2), extra_len = le(z, at + 30, 2);
    const uint64_t comment_len = le(z, at + 32, 2);
    uint64_t local = le(z, at + 42, 4);
    need(at + 46, name_len + extra_len + comment_len, "central directory entry");
    const std::string name = z.substr(at + 46, name_len);
    // zip64 extra field: the 64-bit values of the fields that read 0xFFFFFFFF, in order.
    for (uint64_t e = at + 46 + name_len; e + 4 <= at + 46 + name_len + extra_len;) {
      const uint64_t id = le(z, e, 2), len = le(z, e + 2, 2);
      uint64_t f = e + 4;
      if (id == 1) {
        for (uint64_t* v : {&usize, &size, &local}) {
          if (*v == 0xFFFFFFFF && f + 8 <= e + 4 + len) {
            *v = le(z, f, 8);
            f += 8;
          }
        }
      }
      e += 4 + len;
    }
    if (method != 0) fail("entry " + name + " is compressed; torch.save stores entries");
    if (size != usize) fail("entry " + name + ": stored sizes disagree");
    need(local, 30, "local header");
    if (le(z, local, 4) != 0x04034b50) fail("bad local header of " + name);
    const uint64_t begin = local + 30 + le(z, local + 26, 2) + le(z, local + 28, 2);
    need(begin, size, ("entry " + name).c_str());
    index.entries[name] = {begin, begin + size};
    at += 46 + name_len + extra_len + comment_len;
  }
  return index;
}

// A value on the pickle machine's stack.
struct Value;
using ValuePtr = std::shared_ptr<Value>;
struct Value {
  enum Kind {
    kNone,
    kBool,
    kInt,
    kFloat,
    kString,
    kTuple,
    kList,
    kDict,
    kGlobal,
    kStorage,
    kTensor,
    kMark
  } kind = kNone;
  int64_t i = 0;
  double f = 0;
  std::string s;                // string, global name, storage key
  std::vector<ValuePtr> items;  // tuple, list
  std::vector<std::pair<ValuePtr, ValuePtr>> dict;
  torch::ScalarType dtype = torch::kFloat32;  // storage
  torch::Tensor tensor;                       // storage data (1-D) or a rebuilt tensor
};

ValuePtr make(Value::Kind k) {
  auto v = std::make_shared<Value>();
  v->kind = k;
  return v;
}

// The globals a state dict uses; the storage classes map to their dtype.
const std::map<std::string, torch::ScalarType>& storage_types() {
  static const std::map<std::string, torch::ScalarType> kTypes = {
      {"torch.FloatStorage", torch::kFloat32}, {"torch.DoubleStorage", torch::kFloat64},
      {"torch.HalfStorage", torch::kFloat16},  {"torch.BFloat16Storage", torch::kBFloat16},
      {"torch.LongStorage", torch::kInt64},    {"torch.IntStorage", torch::kInt32},
      {"torch.ShortStorage", torch::kInt16},   {"torch.CharStorage", torch::kInt8},
      {"torch.ByteStorage", torch::kUInt8},    {"torch.BoolStorage", torch::kBool}};
  return kTypes;
}

class Unpickler {
 public:
  Unpickler(const std::string& file, const ZipIndex& zip, std::string prefix, std::string source)
      : file_(file), zip_(zip), prefix_(std::move(prefix)), source_(std::move(source)) {}
  Unpickler(const Unpickler&) = delete;
  Unpickler& operator=(const Unpickler&) = delete;

  // Values may hold each other in a cycle (a list appended to itself through the memo), which
  // shared_ptr never frees, and may nest deeper than shared_ptr's recursive release has stack
  // for: everything the machine made is taken apart here, iteratively
  // (fuzz/regressions/pytorch_bin/).
  ~Unpickler() {
    std::vector<ValuePtr> work(stack_.begin(), stack_.end());
    for (auto& [key, value] : memo_) work.push_back(std::move(value));
    work.push_back(std::move(result_));
    while (!work.empty()) {
      ValuePtr v = std::move(work.back());
      work.pop_back();
      if (!v) continue;
      for (auto& item : v->items) work.push_back(std::move(item));
      for (auto& [key, value] : v->dict) {
        work.push_back(std::move(key));
        work.push_back(std::move(value));
      }
      v->items.clear();
      v->dict.clear();
    }
  }

  ValuePtr run(uint64_t begin, uint64_t end) {
    pos_ = begin;
    end_ = end;
    while (true) {
      const uint64_t at = pos_;
      const unsigned char op = static_cast<unsigned char>(byte());
      op_at_ = at;
      switch (op) {
        case 0x80:
          byte();
          break;  // PROTO
        case 0x95:
          bytes(8);
          break;  // FRAME (protocol 4): a length hint
        case '}':
          push(make(Value::kDict));
          break;
        case ']':
          push(make(Value::kList));
          break;
        case ')':
          push(make(Value::kTuple));
          break;
        case '(':
          push(make(Value::kMark));
          break;
        case 'N':
          push(make(Value::kNone));
          break;
        case 0x88:
        case 0x89: {  // NEWTRUE, NEWFALSE
          auto v = make(Value::kBool);
          v->i = op == 0x88;
          push(v);
          break;
        }
        case 'K':
          push_int(static_cast<unsigned char>(byte()));
          break;
        case 'M':
          push_int(static_cast<int64_t>(le(bytes(2), 0, 2)));
          break;
        case 'J':
          push_int(static_cast<int32_t>(le(bytes(4), 0, 4)));
          break;
        case 0x8a: {  // LONG1: little-endian two's complement
          const int n = static_cast<unsigned char>(byte());
          if (n > 8) fail("integer wider than 64 bits");
          const std::string b = bytes(n);
          uint64_t v = n ? le(b, 0, n) : 0;
          if (n > 0 && n < 8 && (static_cast<unsigned char>(b[n - 1]) & 0x80)) {
            v |= ~uint64_t{0} << (8 * n);
          }
          push_int(static_cast<int64_t>(v));
          break;
        }
        case 'G': {  // BINFLOAT, big-endian
          const std::string b = bytes(8);
          uint64_t v = 0;
          for (int k = 0; k < 8; ++k) v = (v << 8) | static_cast<unsigned char>(b[k]);
          auto f = make(Value::kFloat);
          std::memcpy(&f->f, &v, 8);
          push(f);
          break;
        }
        case 'X':
          push_str(bytes(le(bytes(4), 0, 4)));
          break;  // BINUNICODE
        case 0x8c:
          push_str(bytes(static_cast<unsigned char>(byte())));
          break;  // SHORT_BINUNICODE
        case 'U':
          push_str(bytes(static_cast<unsigned char>(byte())));
          break;  // SHORT_BINSTRING
        case 'q':
          memo_put(static_cast<unsigned char>(byte()));
          break;  // BINPUT
        case 'r':
          memo_put(le(bytes(4), 0, 4));
          break;  // LONG_BINPUT
        case 0x94:
          memo_put(memo_.size());
          break;  // MEMOIZE
        case 'h':
          memo_get(static_cast<unsigned char>(byte()));
          break;  // BINGET
        case 'j':
          memo_get(le(bytes(4), 0, 4));
          break;  // LONG_BINGET
        case 't': {
          auto t = make(Value::kTuple);
          t->items = pop_mark();
          push(t);
          break;
        }
        case 0x85:
        case 0x86:
        case 0x87: {  // TUPLE1..3
          auto t = make(Value::kTuple);
          t->items.resize(op - 0x84);
          for (size_t k = t->items.size(); k-- > 0;) t->items[k] = pop();
          push(t);
          break;
        }
        case 'c': {  // GLOBAL "module\nname\n"
          const std::string module = line(), name = line();
          global(module + "." + name);
          break;
        }
        case 0x93: {  // STACK_GLOBAL
          ValuePtr name = pop(), module = pop();
          if (module->kind != Value::kString || name->kind != Value::kString) {
            fail("STACK_GLOBAL needs two strings");
          }
          global(module->s + "." + name->s);
          break;
        }
        case 'Q':
          push(persistent(pop()));
          break;  // BINPERSID
        case 'R': {
          ValuePtr args = pop(), fn = pop();
          push(reduce(*fn, *args));
          break;
        }
        case 's': {  // SETITEM
          ValuePtr value = pop(), key = pop();
          top(Value::kDict, "SETITEM")->dict.emplace_back(key, value);
          break;
        }
        case 'u': {  // SETITEMS
          std::vector<ValuePtr> kv = pop_mark();
          if (kv.size() % 2) fail("SETITEMS with an odd number of items");
          ValuePtr d = top(Value::kDict, "SETITEMS");
          for (size_t k = 0; k < kv.size(); k += 2) d->dict.emplace_back(kv[k], kv[k + 1]);
          break;
        }
        case 'a': {  // APPEND
          ValuePtr v = pop();
          top(Value::kList, "APPEND")->items.push_back(v);
          break;
        }
        case 'e': {  // APPENDS
          std::vector<ValuePtr> vs = pop_mark();
          ValuePtr l = top(Value::kList, "APPENDS");
          l->items.insert(l->items.end(), vs.begin(), vs.end());
          break;
        }
        case 'b': {  // BUILD: only an OrderedDict's empty state
          ValuePtr state = pop();
          if (state->kind != Value::kNone &&
              !(state->kind == Value::kDict && state->dict.empty())) {
            fail("BUILD with a state (only tensors and dicts are read)");
          }
          break;
        }
        case '.':
          result_ = pop();  // as Python's STOP: the top of the stack is the result
          return result_;
        default:
          fail(fmt::format("opcode 0x{:02x} is not one a state dict needs", op));
      }
    }
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw UserError(
        fmt::format("{}: data.pkl byte {}: {} (cohex reads weights only, as "
                    "torch.load(weights_only=True))",
                    source_, op_at_ - begin_offset(), what));
  }
  uint64_t begin_offset() const { return zip_.entries.at(prefix_ + "data.pkl").first; }
  char byte() {
    if (pos_ >= end_) fail("the pickle ends before STOP");
    return file_[pos_++];
  }
  std::string bytes(uint64_t n) {
    if (n > end_ - pos_) fail("a string or number runs past the end of the pickle");
    pos_ += n;
    return file_.substr(pos_ - n, n);
  }
  std::string line() {
    const size_t nl = file_.find('\n', pos_);
    if (nl == std::string::npos || nl >= end_) fail("GLOBAL without its newline");
    std::string s = file_.substr(pos_, nl - pos_);
    pos_ = nl + 1;
    return s;
  }
  void push(ValuePtr v) {
    if (stack_.size() > 1000000) fail("stack too deep");
    stack_.push_back(std::move(v));
  }
  void push_int(int64_t v) {
    auto i = make(Value::kInt);
    i->i = v;
    push(i);
  }
  void push_str(std::string s) {
    auto v = make(Value::kString);
    v->s = std::move(s);
    push(v);
  }
  ValuePtr pop() {
    if (stack_.empty() || stack_.back()->kind == Value::kMark) fail("stack underflow");
    ValuePtr v = stack_.back();
    stack_.pop_back();
    return v;
  }
  ValuePtr top(Value::Kind kind, const char* op) {
    if (stack_.empty() || stack_.back()->kind != kind) fail(std::string(op) + " on the wrong type");
    return stack_.back();
  }
  std::vector<ValuePtr> pop_mark() {
    size_t m = stack_.size();
    while (m > 0 && stack_[m - 1]->kind != Value::kMark) --m;
    if (m == 0) fail("no MARK");
    std::vector<ValuePtr> items(stack_.begin() + m, stack_.end());
    stack_.resize(m - 1);
    return items;
  }
  void memo_put(uint64_t k) {
    if (stack_.empty()) fail("memo put on an empty stack");
    if (k > 10000000) fail("memo index too large");
    memo_[k] = stack_.back();
  }
  void memo_get(uint64_t k) {
    auto it = memo_.find(k);
    if (it == memo_.end()) fail(fmt::format("memo {} was never put", k));
    push(it->second);
  }
  void global(const std::string& name) {
    if (name != "collections.OrderedDict" && name != "torch._utils._rebuild_tensor_v2" &&
        name != "torch._utils._rebuild_parameter" && !storage_types().count(name)) {
      fail("global " + name + " is not allowed");
    }
    auto g = make(Value::kGlobal);
    g->s = name;
    push(g);
  }
  // ('storage', torch.<T>Storage, key, location, numel): the record data/<key>.
  ValuePtr persistent(const ValuePtr& pid) {
    const auto& t = pid->items;
    if (pid->kind != Value::kTuple || t.size() != 5 || t[0]->kind != Value::kString ||
        t[0]->s != "storage" || t[1]->kind != Value::kGlobal || t[2]->kind != Value::kString ||
        t[4]->kind != Value::kInt) {
      fail("a persistent id other than ('storage', type, key, location, numel)");
    }
    auto type = storage_types().find(t[1]->s);
    if (type == storage_types().end()) fail("storage type " + t[1]->s);
    auto record = zip_.entries.find(prefix_ + "data/" + t[2]->s);
    if (record == zip_.entries.end()) fail("no record data/" + t[2]->s + " in the zip");
    const int64_t numel = t[4]->i;
    const uint64_t bytes = record->second.second - record->second.first;
    const uint64_t elem = c10::elementSize(type->second);
    if (numel < 0 || static_cast<uint64_t>(numel) > bytes / elem ||
        static_cast<uint64_t>(numel) * elem != bytes) {
      fail(fmt::format("storage {} holds {} bytes, not {} elements of {} bytes", t[2]->s, bytes,
                       numel, elem));
    }
    auto s = make(Value::kStorage);
    s->dtype = type->second;
    s->s = t[2]->s;
    s->tensor = torch::empty({numel}, torch::TensorOptions().dtype(type->second));
    if (bytes) std::memcpy(s->tensor.data_ptr(), file_.data() + record->second.first, bytes);
    return s;
  }
  std::vector<int64_t> ints(const ValuePtr& v, const char* what) {
    if (v->kind != Value::kTuple) fail(std::string(what) + " must be a tuple");
    std::vector<int64_t> out;
    for (const auto& x : v->items) {
      if (x->kind != Value::kInt || x->i < 0) fail(std::string(what) + " must hold integers >= 0");
      out.push_back(x->i);
    }
    return out;
  }
  ValuePtr reduce(const Value& fn, const Value& args) {
    if (fn.kind != Value::kGlobal || args.kind != Value::kTuple) fail("REDUCE of a non-global");
    const auto& a = args.items;
    if (fn.s == "collections.OrderedDict") {
      if (!a.empty()) fail("OrderedDict with arguments");
      return make(Value::kDict);
    }
    if (fn.s == "torch._utils._rebuild_parameter") {
      if (a.size() < 1 || a[0]->kind != Value::kTensor) fail("_rebuild_parameter needs a tensor");
      return a[0];
    }
    if (fn.s == "torch._utils._rebuild_tensor_v2") {
      if (a.size() < 4 || a[0]->kind != Value::kStorage || a[1]->kind != Value::kInt) {
        fail("_rebuild_tensor_v2(storage, offset, size, stride, ...) expected");
      }
      const std::vector<int64_t> size = ints(a[2], "size"), stride = ints(a[3], "stride");
      if (size.size() != stride.size()) fail("size and stride differ in length");
      // The furthest element the view reaches must lie inside the storage.
      const int64_t numel = a[0]->tensor.numel(), offset = a[1]->i;
      int64_t last = offset, count = 1;
      for (size_t k = 0; k < size.size(); ++k) {
        if (size[k] == 0) count = 0;
        if (size[k] > 0) {
          if (stride[k] > (std::numeric_limits<int64_t>::max() - last) / size[k]) {
            fail("a tensor view overflows");
          }
          last += (size[k] - 1) * stride[k];
        }
      }
      if (offset < 0 || (count > 0 && last >= numel)) {
        fail(fmt::format("a tensor view reaches element {} of a storage of {}", last, numel));
      }
      // A view with more elements than its storage repeats it (a stride of 0): a few bytes of
      // file would become terabytes in memory. A state dict never holds one.
      for (int64_t s : size) {
        if (s > 0 && count > numel / s) fail("a tensor view has more elements than its storage");
        count *= s;
      }
      auto t = make(Value::kTensor);
      t->tensor = a[0]->tensor.as_strided(size, stride, offset).clone(at::MemoryFormat::Contiguous);
      return t;
    }
    fail("REDUCE of " + fn.s);
  }

  const std::string& file_;
  const ZipIndex& zip_;
  std::string prefix_;
  std::string source_;
  uint64_t pos_ = 0, end_ = 0, op_at_ = 0;
  std::vector<ValuePtr> stack_;
  std::map<uint64_t, ValuePtr> memo_;
  ValuePtr result_;  // what STOP returned, kept for the destructor
};

}  // namespace

NamedTensors parse_pytorch_bin(const std::string& bytes, const std::string& source) {
  const ZipIndex zip = read_zip(bytes, source);
  // torch.save puts every record under one folder, named after the file.
  std::string prefix;
  int found = 0;
  for (const auto& [name, range] : zip.entries) {
    const std::string tail = "data.pkl";
    if (name.size() >= tail.size() &&
        name.compare(name.size() - tail.size(), tail.size(), tail) == 0 &&
        (name.size() == tail.size() || name[name.size() - tail.size() - 1] == '/')) {
      prefix = name.substr(0, name.size() - tail.size());
      ++found;
    }
  }
  if (found != 1) {
    throw UserError(source +
                    ": not a PyTorch checkpoint (expected one data.pkl in the zip, found " +
                    std::to_string(found) + ")");
  }
  const auto& [begin, end] = zip.entries.at(prefix + "data.pkl");
  Unpickler u(bytes, zip, prefix, source);
  const ValuePtr root = u.run(begin, end);
  if (root->kind != Value::kDict) {
    throw UserError(source + ": expected a state dict (a dict of tensors)");
  }
  NamedTensors out;
  for (const auto& [k, v] : root->dict) {
    if (k->kind != Value::kString || v->kind != Value::kTensor) {
      throw UserError(source + ": state dict entries must map names to tensors");
    }
    out.emplace_back(k->s, v->tensor);
  }
  return out;
}

}  // namespace cohex::model
