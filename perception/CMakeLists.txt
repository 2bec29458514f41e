# perception/: what the leader learns of the operator: the ideal observer and
# the camera watchers (own z-buffer renderer, OpenCV camera model, detection,
# fusion, Kalman tracking).
safecell_module(safecell_perception
  SOURCES
    association.cc
    camera_model.cc
    chest_tracker.cc
    fusion.cc
    image_noise.cc
    motion_blur.cc
    operator_observer.cc
    renderer.cc
    vest_detector.cc
    watcher_association.cc
    watcher_observer.cc
    watcher_render.cc
    watcher_tracks.cc
    watcher_search.cc
    view_footprint.cc
    watcher_fusion.cc
    bias_consider.cc
    worker_pool.cc
  PUBLIC_DEPS safecell_control safecell_twin opencv_core
  PRIVATE_DEPS opencv_imgproc opencv_calib3d Threads::Threads)
