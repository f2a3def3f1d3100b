#pragma once
// The options of one encoder kind (the `model.<kind>` section), held by value without the network
// config knowing their type: each kind defines its own options struct next to its code.
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <typeinfo>
#include <utility>

#include "fields/field_visitor.h"

namespace mdqn::models {

struct QNetworkConfig;

/// A copyable box for any options struct T that has `static constexpr const char* kKind` and
/// `void visit(fields::FieldVisitor&, const QNetworkConfig&)` (its field list; the network config is
/// there for rules across sections, e.g. n_heads dividing d_model).
class EncoderOptions {
 public:
  EncoderOptions() = default;
  template <class T>
  static EncoderOptions of(T value) {
    EncoderOptions o;
    o.box_ = std::make_unique<Model<T>>(std::move(value));
    return o;
  }
  EncoderOptions(const EncoderOptions& other) : box_(other.box_ ? other.box_->clone() : nullptr) {}
  EncoderOptions& operator=(const EncoderOptions& other) {
    if (this != &other) box_ = other.box_ ? other.box_->clone() : nullptr;
    return *this;
  }
  EncoderOptions(EncoderOptions&&) noexcept = default;
  EncoderOptions& operator=(EncoderOptions&&) noexcept = default;

  template <class T>
  T& as() {
    auto* m = box_ ? dynamic_cast<Model<T>*>(box_.get()) : nullptr;
    if (!m) throw std::logic_error(std::string("encoder options: not of kind ") + T::kKind);
    return m->value;
  }
  template <class T>
  const T& as() const {
    return const_cast<EncoderOptions*>(this)->as<T>();
  }
  void visit(fields::FieldVisitor& v, const QNetworkConfig& net) {
    if (box_) box_->visit(v, net);
  }
  explicit operator bool() const { return box_ != nullptr; }

 private:
  struct Concept {
    virtual ~Concept() = default;
    virtual std::unique_ptr<Concept> clone() const = 0;
    virtual void visit(fields::FieldVisitor& v, const QNetworkConfig& net) = 0;
  };
  template <class T>
  struct Model final : Concept {
    explicit Model(T v) : value(std::move(v)) {}
    std::unique_ptr<Concept> clone() const override { return std::make_unique<Model>(value); }
    void visit(fields::FieldVisitor& v, const QNetworkConfig& net) override { value.visit(v, net); }
    T value;
  };
  std::unique_ptr<Concept> box_;
};

/// Every registered kind's options, keyed by kind name.
using EncoderOptionsMap = std::map<std::string, EncoderOptions>;

/// The defaults of every registered kind that has options (models/encoders/registry.cpp).
EncoderOptionsMap default_encoder_options();

}  // namespace mdqn::models
