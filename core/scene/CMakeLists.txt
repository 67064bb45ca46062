# core/scene: abstract draw list, orbit camera and the scene builder (no graphics library).
target_sources(derg_core PRIVATE camera.cpp scene_builder.cpp)
