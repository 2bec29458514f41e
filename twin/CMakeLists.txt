# twin/: the robot model (URDF via urdfdom, kinematics via orocos-kdl), the
# meshes (assimp), the Bullet world and the operator's motion; the clearance
# query's interface with its shape checks and broadphase. urdfdom and KDL
# stay private to robot_model.cc, Bullet to the world (cell_world.cc).
safecell_module(safecell_twin
  SOURCES
    cell_world.cc
    clearance_query.cc
    clearance_query_base.cc
    clearance_answer_checks.cc
    clearance_broadphase.cc
    euler_zyx.cc
    human_avatar.cc
    human_body.cc
    mesh.cc
    mesh_io.cc
    operator_script.cc
    robot_model.cc
    shape_builder.cc
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS urdfdom::urdfdom_model orocos_kdl::orocos_kdl assimp::assimp Bullet::Collision)

# The clearance backends, each its own target behind twin/clearance_query.h
# (as tesseract gives each collision backend its own): FCL with libccd (the
# reference), and Bullet's GJK/EPA (the cross-check and fallback).
safecell_module(safecell_clearance_fcl
  SOURCES clearance_fcl.cc
  PUBLIC_DEPS safecell_twin
  PRIVATE_DEPS fcl)
safecell_module(safecell_clearance_bullet
  SOURCES clearance_bullet.cc
  PUBLIC_DEPS safecell_twin
  PRIVATE_DEPS Bullet::Collision)

# The backends by name (MakeClearanceQuery) and the whole-cell query
# (cell_clearance: every robot link and load against every body part and
# station, with the fallback backend).
safecell_module(safecell_clearance
  SOURCES
    cell_clearance.cc
    clearance_factory.cc
  PUBLIC_DEPS safecell_twin
  PRIVATE_DEPS safecell_clearance_fcl safecell_clearance_bullet)
