#pragma once
// HDF5 helpers shared by the model file (model_file.cpp) and the run file (run_output.cpp): groups that
// remember their creation order (so h5dump and h5py list members as they were written) and scalar
// attributes.
#include <H5Cpp.h>

#include <string>

namespace plantdem::io::h5 {

inline H5::Group make_group(H5::Group& parent, const std::string& name) {
  // C API for the creation property (the C++ wrappers cannot set link creation order); the wrapper
  // constructed from a raw id takes a reference of its own, so ours is released right away or the
  // file would stay open (and locked) after the writer closes it.
  const hid_t gcpl = H5Pcreate(H5P_GROUP_CREATE);
  H5Pset_link_creation_order(gcpl, H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED);
  const hid_t gid = H5Gcreate2(parent.getId(), name.c_str(), H5P_DEFAULT, gcpl, H5P_DEFAULT);
  H5Pclose(gcpl);
  if (gid < 0) throw H5::GroupIException("make_group", "cannot create group '" + name + "'");
  H5::Group g(gid);
  H5Idec_ref(gid);
  return g;
}

inline void put(H5::H5Object& obj, const std::string& key, const std::string& value) {
  H5::StrType t(H5::PredType::C_S1, H5T_VARIABLE);
  H5::Attribute a = obj.createAttribute(key, t, H5::DataSpace(H5S_SCALAR));
  a.write(t, value);
}
inline void put(H5::H5Object& obj, const std::string& key, double value) {
  H5::Attribute a = obj.createAttribute(key, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(H5S_SCALAR));
  a.write(H5::PredType::NATIVE_DOUBLE, &value);
}
inline void put(H5::H5Object& obj, const std::string& key, int value) {
  H5::Attribute a = obj.createAttribute(key, H5::PredType::NATIVE_INT, H5::DataSpace(H5S_SCALAR));
  a.write(H5::PredType::NATIVE_INT, &value);
}

}  // namespace plantdem::io::h5
