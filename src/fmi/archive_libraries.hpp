#pragma once
// libzip (FMU archives) and libxml2 (modelDescription.xml), opened on first use (core/shared_library.hpp):
// only export-fmu, fmu-check and an FMU co-simulation touch them. The headers give the signatures.
#include <libxml/parser.h>
#include <libxml/tree.h>
#include <zip.h>

namespace pneushield::fmi {

struct ZipLibrary {
  decltype(&::zip_open) open;
  decltype(&::zip_close) close;
  decltype(&::zip_discard) discard;
  decltype(&::zip_strerror) strerror;
  decltype(&::zip_error_init_with_code) error_init_with_code;
  decltype(&::zip_error_strerror) error_strerror;
  decltype(&::zip_error_fini) error_fini;
  decltype(&::zip_get_num_entries) get_num_entries;
  decltype(&::zip_get_name) get_name;
  decltype(&::zip_fopen_index) fopen_index;
  decltype(&::zip_fread) fread;
  decltype(&::zip_fclose) fclose;
  decltype(&::zip_source_buffer) source_buffer;
  decltype(&::zip_source_free) source_free;
  decltype(&::zip_file_add) file_add;
  decltype(&::zip_dir_add) dir_add;
};
// Opens libzip on the first call; InputError when it cannot be loaded.
const ZipLibrary& Zip();

struct XmlLibrary {
  decltype(&::xmlReadMemory) read_memory;
  decltype(&::xmlGetLastError) get_last_error;
  decltype(&::xmlFreeDoc) free_doc;
  decltype(&::xmlDocGetRootElement) doc_get_root_element;
  decltype(&::xmlGetProp) get_prop;
  decltype(&::xmlStrcmp) compare;
  decltype(&::xmlGetLineNo) get_line_no;
  // What the header's xmlFree names: a per-thread allocator entry or a global one, by build.
#if defined(LIBXML_THREAD_ALLOC_ENABLED) && defined(LIBXML_THREAD_ENABLED)
  decltype(&::__xmlFree) free_function;
  void Free(void* memory) const { (*free_function())(memory); }
#else
  xmlFreeFunc* free_variable;
  void Free(void* memory) const { (*free_variable)(memory); }
#endif
};
// Opens libxml2 on the first call; InputError when it cannot be loaded.
const XmlLibrary& Xml();

}  // namespace pneushield::fmi
