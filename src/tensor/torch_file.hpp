// PyTorch checkpoints (.pt, what torch.save writes), read without Python.
//
// It lives in `tensor` beside npy.hpp and h5.hpp because it is one more tensor file format, and
// because `nn` (WavLM, which loads Microsoft's WavLM-Large.pt as published) and the importers
// both need it; `data` could not serve `nn`.
//
// Two containers (see docs/pytorch_checkpoints.md):
//   zip (torch >= 1.6): <archive>/data.pkl + <archive>/data/<key> raw storages (stored, 64-byte
//       aligned, Zip64 records), <archive> = the file stem or "archive"; read through libzip.
//   legacy (torch < 1.6, _use_new_zipfile_serialization=False): five pickles back to back
//       (magic, protocol 1001, sys_info, the object, the storage keys), then per key an int64
//       element count and the raw elements.
// The object pickle goes through the restricted unpickler (torch_pickle.hpp). Storages are read
// only when a tensor is asked for, straight into its buffer, so a 1.26 GB model costs its
// weights once.
#pragma once
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "tensor/tensor.hpp"
#include "tensor/torch_pickle.hpp"

DG_NAMESPACE_BEGIN

class TorchFile {
 public:
  // Opens and parses the pickle; a file that is neither format, or is malformed, truncated or
  // names anything beyond tensors and plain containers, is a dg::Error naming the file.
  explicit TorchFile(const std::string& path);
  ~TorchFile();
  TorchFile(const TorchFile&) = delete;
  TorchFile& operator=(const TorchFile&) = delete;

  const std::string& path() const;
  const PyValue& root() const;
  bool is_zip() const;

  // The tensor's values as `real`, contiguous in its logical shape (a strided view of a shared
  // storage is gathered). float16/bfloat16/float64/integer storages are converted.
  Tensor read(const TorchTensorRef& t, const std::string& name = "") const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The entries of a dict whose values are all tensors (a state_dict), in file order. Any other
// value is a dg::Error naming its key and `what`.
std::vector<std::pair<std::string, TorchTensorRef>> torch_tensor_dict(const PyValue& dict, const std::string& what);

DG_NAMESPACE_END
