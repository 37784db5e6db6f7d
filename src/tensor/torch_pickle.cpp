#include "tensor/torch_pickle.hpp"

#include <cstring>
#include <unordered_map>

#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

int64_t torch_dtype_size(TorchDType t) {
  switch (t) {
    case TorchDType::Float64:
    case TorchDType::Int64: return 8;
    case TorchDType::Float32:
    case TorchDType::Int32: return 4;
    case TorchDType::Float16:
    case TorchDType::BFloat16:
    case TorchDType::Int16: return 2;
    default: return 1;
  }
}

const char* torch_dtype_name(TorchDType t) {
  switch (t) {
    case TorchDType::Float32: return "float32";
    case TorchDType::Float64: return "float64";
    case TorchDType::Float16: return "float16";
    case TorchDType::BFloat16: return "bfloat16";
    case TorchDType::Int64: return "int64";
    case TorchDType::Int32: return "int32";
    case TorchDType::Int16: return "int16";
    case TorchDType::Int8: return "int8";
    case TorchDType::UInt8: return "uint8";
    case TorchDType::Bool: return "bool";
  }
  return "?";
}

int64_t TorchTensorRef::numel() const {
  int64_t n = 1;
  for (int64_t s : sizes) n *= s;
  return n;
}

const PyValue* PyValue::get(const std::string& key) const {
  if (kind != Kind::Dict) return nullptr;
  for (const auto& [k, v] : *entries)
    if (k.kind == Kind::String && k.s == key) return &v;
  return nullptr;
}

std::string PyValue::describe() const {
  switch (kind) {
    case Kind::None: return "None";
    case Kind::Bool: return b ? "True" : "False";
    case Kind::Int: return "int " + std::to_string(i);
    case Kind::Float: return "float " + std::to_string(f);
    case Kind::String: return "str '" + s + "'";
    case Kind::Bytes: return "bytes";
    case Kind::List: return "list of " + std::to_string(items->size());
    case Kind::Tuple: return "tuple of " + std::to_string(items->size());
    case Kind::Dict: return "dict of " + std::to_string(entries->size());
    case Kind::Tensor: return "tensor";
    case Kind::Global: return "global " + s;
    case Kind::Storage: return "storage";
  }
  return "?";
}

namespace {

// The storage classes torch.save names, with the dtype each holds.
bool storage_dtype(const std::string& global, TorchDType* out) {
  static const std::pair<const char*, TorchDType> kTypes[] = {
      {"torch.FloatStorage", TorchDType::Float32},   {"torch.DoubleStorage", TorchDType::Float64},
      {"torch.HalfStorage", TorchDType::Float16},    {"torch.BFloat16Storage", TorchDType::BFloat16},
      {"torch.LongStorage", TorchDType::Int64},      {"torch.IntStorage", TorchDType::Int32},
      {"torch.ShortStorage", TorchDType::Int16},     {"torch.CharStorage", TorchDType::Int8},
      {"torch.ByteStorage", TorchDType::UInt8},      {"torch.BoolStorage", TorchDType::Bool}};
  for (const auto& [name, t] : kTypes)
    if (global == name) {
      *out = t;
      return true;
    }
  return false;
}

constexpr const char* kOrderedDict = "collections.OrderedDict";
constexpr const char* kRebuildTensor = "torch._utils._rebuild_tensor_v2";
constexpr const char* kRebuildParameter = "torch._utils._rebuild_parameter";
constexpr const char* kRebuildParameterState = "torch._utils._rebuild_parameter_with_state";

bool allowed_global(const std::string& g) {
  TorchDType t;
  return g == kOrderedDict || g == kRebuildTensor || g == kRebuildParameter || g == kRebuildParameterState ||
         storage_dtype(g, &t);
}

PyValue make(PyValue::Kind k) {
  PyValue v;
  v.kind = k;
  if (k == PyValue::Kind::List || k == PyValue::Kind::Tuple) v.items = std::make_shared<std::vector<PyValue>>();
  if (k == PyValue::Kind::Dict) v.entries = std::make_shared<std::vector<std::pair<PyValue, PyValue>>>();
  return v;
}

class Unpickler {
 public:
  Unpickler(const unsigned char* p, size_t n, const std::string& what) : p_(p), n_(n), what_(what) {}

  PyValue run(size_t* consumed) {
    for (;;) {
      op_at_ = pos_;
      const unsigned char op = u8();
      switch (op) {
        case 0x80: u8(); break;      // PROTO
        case 0x95: bytes(8); break;  // FRAME: a length hint only
        case '(': marks_.push_back(stack_.size()); break;
        case '}': push(make(PyValue::Kind::Dict)); break;
        case ']': push(make(PyValue::Kind::List)); break;
        case ')': push(make(PyValue::Kind::Tuple)); break;
        case 't': push(sequence(PyValue::Kind::Tuple, pop_mark())); break;
        case 'l': push(sequence(PyValue::Kind::List, pop_mark())); break;
        case 'd': {
          std::vector<PyValue> kv = pop_mark();
          PyValue d = make(PyValue::Kind::Dict);
          set_items(d, kv);
          push(d);
          break;
        }
        case 0x85: case 0x86: case 0x87: {  // TUPLE1/2/3
          const size_t k = op - 0x84;
          need(k);
          std::vector<PyValue> v(stack_.end() - static_cast<std::ptrdiff_t>(k), stack_.end());
          stack_.resize(stack_.size() - k);
          push(sequence(PyValue::Kind::Tuple, std::move(v)));
          break;
        }
        case 'X': push_string(PyValue::Kind::String, le(4)); break;     // BINUNICODE
        case 0x8c: push_string(PyValue::Kind::String, u8()); break;     // SHORT_BINUNICODE
        case 0x8d: push_string(PyValue::Kind::String, le(8)); break;    // BINUNICODE8
        case 'U': push_string(PyValue::Kind::String, u8()); break;      // SHORT_BINSTRING
        case 'T': push_string(PyValue::Kind::String, signed_len(4)); break;  // BINSTRING
        case 'B': push_string(PyValue::Kind::Bytes, le(4)); break;      // BINBYTES
        case 'C': push_string(PyValue::Kind::Bytes, u8()); break;       // SHORT_BINBYTES
        case 'J': push_int(static_cast<int32_t>(static_cast<uint32_t>(le(4)))); break;  // BININT
        case 'K': push_int(u8()); break;                                // BININT1
        case 'M': push_int(static_cast<int64_t>(le(2))); break;         // BININT2
        case 0x8a: long1(); break;                                      // LONG1
        case 'G': {                                                     // BINFLOAT, big-endian
          const unsigned char* b = bytes(8);
          uint64_t bits = 0;
          for (int k = 0; k < 8; ++k) bits = bits << 8 | b[k];
          PyValue v = make(PyValue::Kind::Float);
          std::memcpy(&v.f, &bits, 8);
          push(v);
          break;
        }
        case 'N': push(make(PyValue::Kind::None)); break;
        case 0x88: case 0x89: {  // NEWTRUE / NEWFALSE
          PyValue v = make(PyValue::Kind::Bool);
          v.b = op == 0x88;
          push(v);
          break;
        }
        case 'c': {  // GLOBAL module\nname\n
          const std::string module = line(), name = line();
          push(global(module + "." + name));
          break;
        }
        case 0x93: {  // STACK_GLOBAL
          PyValue name = pop(), module = pop();
          DG_CHECK(name.is_string() && module.is_string(), where(), "STACK_GLOBAL needs two strings");
          push(global(module.s + "." + name.s));
          break;
        }
        case 'R': {  // REDUCE
          PyValue args = pop(), fn = pop();
          push(reduce(fn, args));
          break;
        }
        case 'b': {  // BUILD: only the state_dict's _metadata is expected; it is dropped
          PyValue state = pop();
          need(1);
          DG_CHECK(stack_.back().kind == PyValue::Kind::Dict, where(), "BUILD on ", stack_.back().describe(),
                   " (only an OrderedDict's metadata is accepted)");
          break;
        }
        case 'Q': push(persistent(pop())); break;  // BINPERSID
        case 'q': memo_put(u8()); break;           // BINPUT
        case 'r': memo_put(le(4)); break;          // LONG_BINPUT
        case 0x94: memo_put(memo_.size()); break;  // MEMOIZE
        case 'h': memo_get(u8()); break;           // BINGET
        case 'j': memo_get(le(4)); break;          // LONG_BINGET
        case 's': {                                // SETITEM
          PyValue v = pop(), k = pop();
          need(1);
          std::vector<PyValue> kv{k, v};
          set_items(stack_.back(), kv);
          break;
        }
        case 'u': {  // SETITEMS
          std::vector<PyValue> kv = pop_mark();
          need(1);
          set_items(stack_.back(), kv);
          break;
        }
        // One and many of a kind (SETITEM/SETITEMS, APPEND/APPENDS): parallel cases of the opcode switch.
        case 'a': {  // APPEND
          PyValue v = pop();
          need(1);
          append(stack_.back(), {v});
          break;
        }
        case 'e': {  // APPENDS
          std::vector<PyValue> v = pop_mark();
          need(1);
          append(stack_.back(), v);
          break;
        }
        case '.': {  // STOP
          DG_CHECK(stack_.size() == 1 && marks_.empty(), where(), "STOP with ", stack_.size(), " values on the stack");
          if (consumed) *consumed = pos_;
          return stack_.back();
        }
        default:
          DG_FAIL(where(), "opcode 0x", hex(op), printable(op),
                  " is not one torch.save writes for tensors and plain containers; refusing the file");
      }
    }
  }

 private:
  std::string where() const { return what_ + ": pickle byte " + std::to_string(op_at_) + ": "; }
  static std::string hex(unsigned v) {
    const char* d = "0123456789abcdef";
    return std::string{d[(v >> 4) & 15], d[v & 15]};
  }
  static std::string printable(unsigned char c) {
    return c >= 32 && c < 127 ? std::string(" ('") + char(c) + "')" : std::string();
  }

  const unsigned char* bytes(size_t k) {
    DG_CHECK(k <= n_ - pos_, what_, ": the pickle ends early (byte ", pos_, " of ", n_, ", needed ", k, " more)");
    const unsigned char* b = p_ + pos_;
    pos_ += k;
    return b;
  }
  unsigned u8() { return *bytes(1); }
  uint64_t le(int k) {
    const unsigned char* b = bytes(k);
    uint64_t v = 0;
    for (int j = k - 1; j >= 0; --j) v = v << 8 | b[j];
    return v;
  }
  uint64_t signed_len(int k) {
    const int32_t v = static_cast<int32_t>(static_cast<uint32_t>(le(k)));
    DG_CHECK(v >= 0, where(), "negative string length");
    return static_cast<uint64_t>(v);
  }
  std::string line() {
    std::string s;
    for (;;) {
      const char c = static_cast<char>(u8());
      if (c == '\n') return s;
      DG_CHECK(s.size() < 256, where(), "GLOBAL name longer than 256 bytes");
      s += c;
    }
  }

  void push(PyValue v) { stack_.push_back(std::move(v)); }
  void need(size_t k) {
    const size_t floor = marks_.empty() ? 0 : marks_.back();
    DG_CHECK(stack_.size() >= floor + k, where(), "stack underflow");
  }
  PyValue pop() {
    need(1);
    PyValue v = std::move(stack_.back());
    stack_.pop_back();
    return v;
  }
  std::vector<PyValue> pop_mark() {
    DG_CHECK(!marks_.empty(), where(), "no MARK to pop to");
    const size_t m = marks_.back();
    marks_.pop_back();
    std::vector<PyValue> v(stack_.begin() + static_cast<std::ptrdiff_t>(m), stack_.end());
    stack_.resize(m);
    return v;
  }
  static PyValue sequence(PyValue::Kind k, std::vector<PyValue> v) {
    PyValue s = make(k);
    *s.items = std::move(v);
    return s;
  }
  void push_string(PyValue::Kind k, uint64_t len) {
    DG_CHECK(len <= n_ - pos_, what_, ": the pickle ends inside a string (byte ", pos_, ", length ", len, ")");
    PyValue v = make(k);
    const unsigned char* b = bytes(static_cast<size_t>(len));
    v.s.assign(reinterpret_cast<const char*>(b), static_cast<size_t>(len));
    push(v);
  }
  void push_int(int64_t i) {
    PyValue v = make(PyValue::Kind::Int);
    v.i = i;
    push(v);
  }
  // LONG1: n little-endian two's-complement bytes. Values beyond int64 (the legacy format's
  // magic number) become Bytes holding the raw little-endian digits.
  void long1() {
    const unsigned n = u8();
    const unsigned char* b = bytes(n);
    if (n > 8) {
      PyValue v = make(PyValue::Kind::Bytes);
      v.s.assign(reinterpret_cast<const char*>(b), n);
      push(v);
      return;
    }
    uint64_t u = 0;
    for (int j = static_cast<int>(n) - 1; j >= 0; --j) u = u << 8 | b[j];
    if (n > 0 && n < 8 && (b[n - 1] & 0x80)) u |= ~uint64_t(0) << (8 * n);  // sign-extend
    push_int(static_cast<int64_t>(u));
  }

  void memo_put(uint64_t idx) {
    need(1);
    memo_[idx] = stack_.back();
  }
  void memo_get(uint64_t idx) {
    auto it = memo_.find(idx);
    DG_CHECK(it != memo_.end(), where(), "memo entry ", idx, " was never stored");
    push(it->second);
  }

  void set_items(PyValue& d, const std::vector<PyValue>& kv) {
    DG_CHECK(d.kind == PyValue::Kind::Dict, where(), "SETITEM(S) on ", d.describe());
    DG_CHECK(kv.size() % 2 == 0, where(), "SETITEMS with an odd number of values");
    for (size_t j = 0; j < kv.size(); j += 2) {
      bool replaced = false;
      if (kv[j].kind == PyValue::Kind::String)
        for (auto& e : *d.entries)
          if (e.first.kind == PyValue::Kind::String && e.first.s == kv[j].s) e.second = kv[j + 1], replaced = true;
      if (!replaced) d.entries->emplace_back(kv[j], kv[j + 1]);
    }
  }
  void append(PyValue& l, const std::vector<PyValue>& v) {
    DG_CHECK(l.kind == PyValue::Kind::List, where(), "APPEND(S) on ", l.describe());
    l.items->insert(l.items->end(), v.begin(), v.end());
  }

  PyValue global(const std::string& name) {
    DG_CHECK(allowed_global(name), where(), "refused global '", name,
             "': a PyTorch checkpoint may only name collections.OrderedDict, torch._utils._rebuild_tensor_v2, "
             "torch._utils._rebuild_parameter and torch.*Storage (nothing from the file is ever executed)");
    PyValue v = make(PyValue::Kind::Global);
    v.s = name;
    return v;
  }

  static bool is_int(const PyValue& v) { return v.kind == PyValue::Kind::Int; }
  std::vector<int64_t> int_tuple(const PyValue& v, const char* what) {
    DG_CHECK(v.kind == PyValue::Kind::Tuple, where(), kRebuildTensor, ": ", what, " is ", v.describe(), ", not a tuple");
    std::vector<int64_t> out;
    for (const PyValue& x : *v.items) {
      DG_CHECK(is_int(x) && x.i >= 0, where(), kRebuildTensor, ": ", what, " holds ", x.describe());
      out.push_back(x.i);
    }
    return out;
  }

  PyValue reduce(const PyValue& fn, const PyValue& args) {
    DG_CHECK(fn.kind == PyValue::Kind::Global, where(), "REDUCE calls ", fn.describe(), ", not a known global");
    DG_CHECK(args.kind == PyValue::Kind::Tuple, where(), "REDUCE of ", fn.s, " with ", args.describe(), " as arguments");
    const std::vector<PyValue>& a = *args.items;
    if (fn.s == kOrderedDict) {
      DG_CHECK(a.empty(), where(), kOrderedDict, " called with arguments (only OrderedDict() is accepted)");
      return make(PyValue::Kind::Dict);
    }
    if (fn.s == kRebuildTensor) {
      DG_CHECK(a.size() == 6 || a.size() == 7, where(), kRebuildTensor, " with ", a.size(), " arguments (expected 6 or 7)");
      DG_CHECK(a[0].kind == PyValue::Kind::Storage, where(), kRebuildTensor, ": first argument is ", a[0].describe());
      DG_CHECK(is_int(a[1]) && a[1].i >= 0, where(), kRebuildTensor, ": storage offset is ", a[1].describe());
      auto t = std::make_shared<TorchTensorRef>(*a[0].tensor);
      t->storage_offset = a[1].i;
      t->sizes = int_tuple(a[2], "size");
      t->strides = int_tuple(a[3], "stride");
      DG_CHECK(t->sizes.size() == t->strides.size(), where(), kRebuildTensor, ": ", t->sizes.size(),
               " sizes but ", t->strides.size(), " strides");
      // The last element the view reads must lie inside its storage.
      int64_t last = t->storage_offset;
      bool empty = false;
      for (size_t k = 0; k < t->sizes.size(); ++k) {
        if (t->sizes[k] == 0) empty = true;
        DG_CHECK(t->sizes[k] < (int64_t(1) << 40) && t->strides[k] < (int64_t(1) << 40), where(), "tensor size or stride out of range");
        last += (t->sizes[k] - 1) * t->strides[k];
      }
      DG_CHECK(empty || last < t->storage_numel, where(), "tensor view reaches element ", last, " of storage '",
               t->storage_key, "', which has ", t->storage_numel);
      PyValue v = make(PyValue::Kind::Tensor);
      v.tensor = t;
      return v;
    }
    if (fn.s == kRebuildParameter || fn.s == kRebuildParameterState) {
      const size_t n = fn.s == kRebuildParameter ? 3 : 4;
      DG_CHECK(a.size() == n, where(), fn.s, " with ", a.size(), " arguments (expected ", n, ")");
      DG_CHECK(a[0].kind == PyValue::Kind::Tensor, where(), fn.s, ": first argument is ", a[0].describe());
      PyValue v = make(PyValue::Kind::Tensor);
      v.tensor = std::make_shared<TorchTensorRef>(*a[0].tensor);
      v.tensor->parameter = true;
      return v;
    }
    DG_FAIL(where(), "refused call of ", fn.s, " (a storage type is not callable)");
  }

  // ('storage', StorageType, key, location, numel[, view_metadata=None])
  PyValue persistent(const PyValue& pid) {
    DG_CHECK(pid.kind == PyValue::Kind::Tuple && (pid.items->size() == 5 || pid.items->size() == 6), where(),
             "persistent id ", pid.describe(), " is not a storage record");
    const std::vector<PyValue>& a = *pid.items;
    DG_CHECK(a[0].is_string() && a[0].s == "storage", where(), "persistent id of kind ", a[0].describe());
    auto t = std::make_shared<TorchTensorRef>();
    DG_CHECK(a[1].kind == PyValue::Kind::Global && storage_dtype(a[1].s, &t->dtype), where(),
             "storage type ", a[1].describe());
    DG_CHECK(a[2].is_string(), where(), "storage key is ", a[2].describe());
    DG_CHECK(a[3].is_string(), where(), "storage location is ", a[3].describe());
    DG_CHECK(is_int(a[4]) && a[4].i >= 0, where(), "storage size is ", a[4].describe());
    DG_CHECK(a.size() == 5 || a[5].kind == PyValue::Kind::None, where(),
             "legacy storage views (view_metadata) are not supported");
    t->storage_key = a[2].s;
    t->location = a[3].s;
    t->storage_numel = a[4].i;
    PyValue v = make(PyValue::Kind::Storage);
    v.tensor = t;
    return v;
  }

  const unsigned char* p_;
  size_t n_, pos_ = 0, op_at_ = 0;
  std::string what_;
  std::vector<PyValue> stack_;
  std::vector<size_t> marks_;
  std::unordered_map<uint64_t, PyValue> memo_;
};

}  // namespace

PyValue unpickle(const unsigned char* bytes, size_t size, const std::string& what, size_t* consumed) {
  return Unpickler(bytes, size, what).run(consumed);
}

DG_NAMESPACE_END
