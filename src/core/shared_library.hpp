#pragma once
// A shared library opened when a command first needs it. libzip and libxml2 (FMUs) and the Ceres fit
// back-end are opened this way, so every other command starts without loading them and the libraries
// they pull in (libcrypto, ICU, SuiteSparse, LAPACK): about 15 ms of start-up on every run.
// A library stays open for the rest of the process.
#include <filesystem>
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

 private:
  void* handle_ = nullptr;
  std::string file_, purpose_;
};

// One of pneushield's own modules: next to the program, in <prefix>/<libdir>/pneushield/ of an
// installed program, where the build put it (`build_path`), or in the configured install folder.
// InputError "<what> <file_name> is not installed (looked in ...)" when none exists.
std::filesystem::path FindPneushieldModule(const std::string& file_name, const std::string& build_path,
                                           const std::string& what);

}  // namespace pneushield
