#pragma once
// What multifocus.cpp's learned atoms and decoder.cpp's learned decoder share: the key of a
// dictionary + camera + training set, and the float64 .npy files kept in the training set's cache_dir.
#include <Eigen/Dense>
#include <optional>
#include <string>

#include "phasebench/methods/sparse/multifocus.h"

namespace phasebench::sparse::detail {

// SHA-256 of everything learned from (dictionary, camera optics without its noise, training set).
std::string cache_key(const Dictionary& d, const simulate::Optics& o, const ContextTraining& t);
// `t.cache_dir`/<key>.npy as a rows x cols matrix (stored row-major [cols, rows]); nullopt when absent,
// unreadable or of another shape.
std::optional<Eigen::MatrixXd> read_cached(const ContextTraining& t, const std::string& key, Eigen::Index rows, Eigen::Index cols);
void write_cached(const ContextTraining& t, const std::string& key, const Eigen::MatrixXd& m);  // skipped if not writable

}  // namespace phasebench::sparse::detail
