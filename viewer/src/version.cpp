#include "lightwell/viewer.h"

#include <OpenImageIO/oiioversion.h>
#include <vtkVersion.h>

namespace lw {

std::string image_library_versions() {
  return std::string("OpenImageIO ") + OIIO_VERSION_STRING + ", VTK " + vtkVersion::GetVTKVersion();
}

}  // namespace lw
