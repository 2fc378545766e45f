#include "fmi/archive_libraries.hpp"

#include "core/shared_library.hpp"

// Sonames read from the libraries found at configure time (CMakeLists.txt).
#ifndef PNEUSHIELD_LIBZIP_SONAME
#define PNEUSHIELD_LIBZIP_SONAME "libzip.so"
#endif
#ifndef PNEUSHIELD_LIBXML2_SONAME
#define PNEUSHIELD_LIBXML2_SONAME "libxml2.so"
#endif

namespace pneushield::fmi {
namespace {

ZipLibrary OpenZip() {
  static const SharedLibrary library(PNEUSHIELD_LIBZIP_SONAME, "reading and writing FMU archives");
  ZipLibrary zip;
  library.Resolve(&zip.open, "zip_open");
  library.Resolve(&zip.close, "zip_close");
  library.Resolve(&zip.discard, "zip_discard");
  library.Resolve(&zip.strerror, "zip_strerror");
  library.Resolve(&zip.error_init_with_code, "zip_error_init_with_code");
  library.Resolve(&zip.error_strerror, "zip_error_strerror");
  library.Resolve(&zip.error_fini, "zip_error_fini");
  library.Resolve(&zip.get_num_entries, "zip_get_num_entries");
  library.Resolve(&zip.get_name, "zip_get_name");
  library.Resolve(&zip.fopen_index, "zip_fopen_index");
  library.Resolve(&zip.fread, "zip_fread");
  library.Resolve(&zip.fclose, "zip_fclose");
  library.Resolve(&zip.source_buffer, "zip_source_buffer");
  library.Resolve(&zip.source_free, "zip_source_free");
  library.Resolve(&zip.file_add, "zip_file_add");
  library.Resolve(&zip.dir_add, "zip_dir_add");
  return zip;
}

XmlLibrary OpenXml() {
  static const SharedLibrary library(PNEUSHIELD_LIBXML2_SONAME, "reading an FMU's modelDescription.xml");
  XmlLibrary xml;
  library.Resolve(&xml.read_memory, "xmlReadMemory");
  library.Resolve(&xml.get_last_error, "xmlGetLastError");
  library.Resolve(&xml.free_doc, "xmlFreeDoc");
  library.Resolve(&xml.doc_get_root_element, "xmlDocGetRootElement");
  library.Resolve(&xml.get_prop, "xmlGetProp");
  library.Resolve(&xml.compare, "xmlStrcmp");
  library.Resolve(&xml.get_line_no, "xmlGetLineNo");
#if defined(LIBXML_THREAD_ALLOC_ENABLED) && defined(LIBXML_THREAD_ENABLED)
  library.Resolve(&xml.free_function, "__xmlFree");
#else
  library.Resolve(&xml.free_variable, "xmlFree");
#endif
  return xml;
}

}  // namespace

const ZipLibrary& Zip() {
  static const ZipLibrary zip = OpenZip();
  return zip;
}

const XmlLibrary& Xml() {
  static const XmlLibrary xml = OpenXml();
  return xml;
}

}  // namespace pneushield::fmi
