#include "VtkInteractorStyle.h"

#include <vtkObjectFactory.h>

namespace pamc::ui {

vtkStandardNewMacro(VtkInteractorStyle);

}  // namespace pamc::ui
