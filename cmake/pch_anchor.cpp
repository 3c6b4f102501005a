// The one source of the objects that own the precompiled torch header (cmake/torch_sources.cmake).
