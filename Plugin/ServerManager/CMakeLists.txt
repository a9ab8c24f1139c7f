# The plug-in's server-manager (client-side) code: the Tornado's initialization helper, which
# loads a scene file into the proxy's properties (File > Open, Scene File).
vtk_module_add_module(TwisterForge::ServerManager
  CLASSES vtkSMTornadoSceneHelper)
vtk_module_link(TwisterForge::ServerManager PRIVATE TwisterForgeKernels)
