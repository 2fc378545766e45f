#pragma once
// A shared library opened when a command first needs it. libzip and libxml2 (FMUs) and the Ceres fit
// back-end are opened this way, so every other command starts without loading them and the libraries
// they pull in (libcrypto, ICU, SuiteSparse, LAPACK): about 15 ms of start-up on every run.
// A library stays open for the rest of the process.
#include <string>

namespace pneushield {

class SharedLibrary {
 public:
  // Opens `file` (a soname or a path). InputError naming `purpose`, the file and the loader's reason
  // when it cannot be opened.
  SharedLibrary(const std::string& file, const std::string& purpose);

  // The address of `symbol`; InputError when the library does not define it.
  void* Symbol(const char* symbol) const;
  template <typename Pointer>
  void Resolve(Pointer* slot, const char* symbol) const {
    *slot = reinterpret_cast<Pointer>(Symbol(symbol));
  }

  const std::string& file() const { return file_; }

 private:
  void* handle_ = nullptr;
  std::string file_, purpose_;
};

}  // namespace pneushield
