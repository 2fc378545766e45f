#include "core/shared_library.hpp"

#include <dlfcn.h>

#include "pneushield/core/error.hpp"

namespace pneushield {

SharedLibrary::SharedLibrary(const std::string& file, const std::string& purpose) : file_(file), purpose_(purpose) {
  handle_ = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle_) {
    const char* why = dlerror();
    throw InputError("cannot load " + file + ", which " + purpose + " needs (" + (why ? why : "unknown reason") +
                     "); is it installed?");
  }
}

void* SharedLibrary::Symbol(const char* symbol) const {
  dlerror();
  void* address = dlsym(handle_, symbol);
  if (!address) {
    const char* why = dlerror();
    throw InputError(file_ + " (needed by " + purpose_ + ") does not define " + symbol + (why ? std::string(" (") + why + ")" : ""));
  }
  return address;
}

}  // namespace pneushield
