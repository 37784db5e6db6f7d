// A restricted unpickler for the pickles torch.save writes (protocol 2, and the few protocol-4
// opcodes newer writers may use). It builds a tree of plain values and never executes
// anything: a .pt file from the internet is untrusted input. Only these globals are known:
//   collections.OrderedDict                         -> Dict
//   torch._utils._rebuild_tensor_v2                 -> TensorRef (storage, offset, sizes, strides)
//   torch._utils._rebuild_parameter(_with_state)    -> the same TensorRef, marked as a parameter
//   torch.{Float,Double,Half,BFloat16,Long,Int,Short,Char,Byte,Bool}Storage -> a storage dtype
// and persistent ids are ('storage', StorageType, key, location, numel[, None]). Any other
// global, opcode, or call is a dg::Error naming it (and the byte offset in the pickle).
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

enum class TorchDType { Float32, Float64, Float16, BFloat16, Int64, Int32, Int16, Int8, UInt8, Bool };
int64_t torch_dtype_size(TorchDType t);
const char* torch_dtype_name(TorchDType t);

// A tensor as the pickle describes it; its values stay in the file until asked for.
struct TorchTensorRef {
  std::string storage_key;  // <archive>/data/<key> (zip) or the legacy record's key
  TorchDType dtype = TorchDType::Float32;
  std::string location;     // "cpu", "cuda:0", ...: recorded, irrelevant for reading
  int64_t storage_numel = 0;
  int64_t storage_offset = 0;  // in elements
  std::vector<int64_t> sizes, strides;  // in elements
  bool parameter = false;   // came through _rebuild_parameter
  int64_t numel() const;
};

struct PyValue {
  enum class Kind { None, Bool, Int, Float, String, Bytes, List, Tuple, Dict, Tensor, Global, Storage };
  Kind kind = Kind::None;
  bool b = false;
  int64_t i = 0;
  double f = 0;
  std::string s;  // String, Bytes, Global ("module.name")
  // List and Tuple items; Dict entries in insertion order. Shared so that a memoised list or
  // dict filled later (APPEND, SETITEMS) is the same object everywhere it is referenced.
  std::shared_ptr<std::vector<PyValue>> items;
  std::shared_ptr<std::vector<std::pair<PyValue, PyValue>>> entries;
  std::shared_ptr<TorchTensorRef> tensor;  // Tensor, and Storage (only its storage fields)

  bool is_string() const { return kind == Kind::String; }
  // Dict lookup by string key; nullptr when absent or not a dict.
  const PyValue* get(const std::string& key) const;
  // "dict", "tensor", "str 'abc'", ... for messages.
  std::string describe() const;
};

// Parses one pickle from bytes[0, size) and returns the value STOP leaves on the stack.
// `consumed` (optional) gets the number of bytes read, for the legacy format's chained pickles.
// `what` names the source in errors.
PyValue unpickle(const unsigned char* bytes, size_t size, const std::string& what, size_t* consumed = nullptr);

DG_NAMESPACE_END
