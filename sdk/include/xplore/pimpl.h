// SPDX-License-Identifier: MIT
// Pimpl<T>: an SDK class's internals behind one pointer, with value semantics (a copy
// copies them), so a plugin that holds the class by value compiles in only a pointer and
// a change inside the SDK needs no ABI bump (sdk/README.md, "The ABI rule").
//
//   class Cem {                        // the header: Impl is only declared
//    public:
//     Cem();
//     XPLORE_PIMPL_MEMBERS(Cem);        // copy, move and destructor, declared
//    private:
//     struct Impl;
//     Pimpl<Impl> impl_;
//   };
//   struct Cem::Impl { ... };           // the source, where Impl is complete
//   XPLORE_PIMPL_MEMBERS_DEFAULT(Cem);  // ... defined there
//
// A moved-from object holds no internals: it may be assigned to or destroyed, nothing else.
#pragma once

#include <memory>
#include <utility>

namespace xplore {

template <class T>
class Pimpl {
 public:
  // Every member is instantiated where it is used, which is where T is complete.
  Pimpl() : p_(std::make_unique<T>()) {}
  template <class... Args>
  explicit Pimpl(std::in_place_t, Args&&... args) : p_(std::make_unique<T>(std::forward<Args>(args)...)) {}
  Pimpl(const Pimpl& other) : p_(other.p_ ? std::make_unique<T>(*other.p_) : nullptr) {}
  Pimpl& operator=(const Pimpl& other) {
    if (this != &other) p_ = other.p_ ? std::make_unique<T>(*other.p_) : nullptr;
    return *this;
  }
  Pimpl(Pimpl&&) noexcept = default;
  Pimpl& operator=(Pimpl&&) noexcept = default;
  ~Pimpl() = default;

  T* operator->() { return p_.get(); }
  const T* operator->() const { return p_.get(); }
  T& operator*() { return *p_; }
  const T& operator*() const { return *p_; }

 private:
  std::unique_ptr<T> p_;
};

}  // namespace xplore

// In a class's header: its copy and move members and destructor, declared (they cannot be
// defined where Impl is incomplete).
#define XPLORE_PIMPL_MEMBERS(Class)            \
  Class(const Class& other);                   \
  Class& operator=(const Class& other);        \
  Class(Class&& other) noexcept;               \
  Class& operator=(Class&& other) noexcept;    \
  ~Class()

// In its source, after Impl's definition: the same members, defaulted (a copy copies Impl).
#define XPLORE_PIMPL_MEMBERS_DEFAULT(Class)                 \
  Class::Class(const Class&) = default;                     \
  Class& Class::operator=(const Class&) = default;          \
  Class::Class(Class&&) noexcept = default;                 \
  Class& Class::operator=(Class&&) noexcept = default;      \
  Class::~Class() = default
