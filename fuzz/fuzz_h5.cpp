// HDF5 inputs: the file opened as a dataset (header, index, every clip's rows) and as a
// checkpoint (root attributes, configuration, every weight under /model). Malformed files must
// be dg::Errors. (Building the model from the configuration is not parsing and is left out, so
// the target links only the readers.)
#include "data/dataset_file.hpp"
#include "fuzz_util.hpp"
#include "nn/checkpoint.hpp"
#include "tensor/error.hpp"
#include "tensor/h5.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const dgfuzz::InputFile in(data, size, ".h5");
  try {
    const dg::H5File f(in.path(), dg::H5File::Mode::Read);
    try {
      const dg::DatasetInfo info = dg::read_dataset_info(f);
      for (const std::string& c : info.clip_names) {
        const std::string g = "/clips/" + c + "/motion";
        const dg::Shape s = f.shape_of(g);
        if (s.ndim() == 2 && s[0] > 0) (void)f.read_rows(g, 0, 1);
      }
      (void)f.read_i64("/windows/train");
    } catch (const dg::Error&) {
    }
    try {
      dg::read_checkpoint_config(f).validate();
      for (const std::string& w : f.datasets_below("/model")) (void)f.read(w);
    } catch (const dg::Error&) {
    }
  } catch (const dg::Error&) {
  }
  return 0;
}
