# twin/: the robot model (URDF via urdfdom, kinematics via orocos-kdl) and
# the operator's motion. urdfdom and KDL stay private to robot_model.cc;
# FCL and Bullet to the clearance backends (and the Bullet world).
safecell_module(safecell_twin
  SOURCES
    cell_clearance.cc
    cell_world.cc
    clearance_bullet.cc
    clearance_fcl.cc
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
  PRIVATE_DEPS urdfdom::urdfdom_model orocos_kdl::orocos_kdl assimp::assimp Bullet::Collision fcl)
