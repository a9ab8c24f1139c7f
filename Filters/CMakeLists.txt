set(classes
  vtkTornadoSource
  vtkTornadoVelocity)

vtk_module_add_module(TwisterForge::Filters
  CLASSES ${classes}
  SOURCES vtkTwisterForgeConvert.cxx
  PRIVATE_HEADERS vtkTwisterForgeConvert.h)
vtk_module_link(TwisterForge::Filters PRIVATE TwisterForgeKernels)
