#include "twin/mesh_io.h"

#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <tuple>
#include <sstream>

namespace safecell::twin {
namespace {

std::string Who(const std::string& path, const std::string& owner) {
  return "mesh '" + path + "' (of " + owner + ")";
}

}  // namespace

namespace {

// A binary glTF's framing (its 12-byte header and each chunk's 8): assimp
// 5.2's reader allocates and clears what a chunk header declares before
// checking it against the file (one flipped byte of a 2 kB .glb asked for
// 4 GB: the mesh fuzzer's find). A file that does not start with the glTF
// magic is left to assimp.
void CheckBinaryGltfFraming(const std::string& path, const std::string& owner) {
  std::ifstream in(path, std::ios::binary);
  unsigned char h[12];
  if (!in.read(reinterpret_cast<char*>(h), sizeof(h)) || std::memcmp(h, "glTF", 4) != 0) return;
  auto u32 = [](const unsigned char* p) {
    return static_cast<std::uint64_t>(p[0]) | static_cast<std::uint64_t>(p[1]) << 8 |
           static_cast<std::uint64_t>(p[2]) << 16 | static_cast<std::uint64_t>(p[3]) << 24;
  };
  std::error_code ec;
  const std::uint64_t size = std::filesystem::file_size(path, ec);
  const std::uint64_t declared = u32(h + 8);
  if (ec || declared != size) {
    throw MeshError(Who(path, owner) + ": its binary glTF header declares " + std::to_string(declared) +
                    " bytes, the file has " + std::to_string(size) + " (truncated or damaged); export it again");
  }
  for (std::uint64_t at = sizeof(h); at < size;) {
    unsigned char c[8];
    in.seekg(static_cast<std::streamoff>(at));
    if (size - at < sizeof(c) || !in.read(reinterpret_cast<char*>(c), sizeof(c))) {
      throw MeshError(Who(path, owner) + ": its binary glTF chunk at byte " + std::to_string(at) +
                      " has no whole 8-byte header (truncated or damaged); export it again");
    }
    const std::uint64_t length = u32(c);
    if (length > size - at - sizeof(c)) {
      throw MeshError(Who(path, owner) + ": its binary glTF chunk at byte " + std::to_string(at) + " declares " +
                      std::to_string(length) + " bytes, beyond the file's end (" + std::to_string(size) +
                      " bytes; damaged); export it again");
    }
    at += sizeof(c) + length;
  }
}

// The file's parts as assimp reads them (vertices finite, at least one
// triangle); throws MeshError.
MeshSet ReadMeshFile(const std::string& path, const std::string& owner) {
  CheckBinaryGltfFraming(path, owner);
  Assimp::Importer importer;
  // Normals dropped before joining: vertices join by position alone (the
  // geometry needs no normals; a file's flat normals would keep every
  // corner apart).
  const aiScene* scene = importer.ReadFile(path, aiProcess_Triangulate | aiProcess_DropNormals |
                                                     aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  if (!scene || !scene->mRootNode) {
    throw MeshError(Who(path, owner) + " could not be read by assimp (" + importer.GetErrorString() +
                    "); export it again as OBJ or STL");
  }
  MeshSet set;
  set.source = path;
  // Walk the node tree, applying each node's transform to its meshes.
  std::function<void(const aiNode*, const aiMatrix4x4&)> walk = [&](const aiNode* node, const aiMatrix4x4& parent) {
    const aiMatrix4x4 X = parent * node->mTransformation;
    for (unsigned k = 0; k < node->mNumMeshes; ++k) {
      const aiMesh* am = scene->mMeshes[node->mMeshes[k]];
      if (!(am->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;  // points and lines: not geometry
      TriangleMesh m;
      m.name = am->mName.length ? am->mName.C_Str() : ("part" + std::to_string(set.parts.size()));
      for (unsigned i = 0; i < am->mNumVertices; ++i) {
        const aiVector3D v = X * am->mVertices[i];
        if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) {
          std::ostringstream os;
          os << Who(path, owner) << ": vertex " << i << " of part '" << m.name << "' is not finite (" << v.x << ", "
             << v.y << ", " << v.z << "); fix the exporting tool's output";
          throw MeshError(os.str());
        }
        m.vertices.emplace_back(v.x, v.y, v.z);
      }
      for (unsigned f = 0; f < am->mNumFaces; ++f) {
        const aiFace& face = am->mFaces[f];
        if (face.mNumIndices != 3) continue;
        m.triangles.emplace_back(static_cast<int>(face.mIndices[0]), static_cast<int>(face.mIndices[1]),
                                 static_cast<int>(face.mIndices[2]));
      }
      if (!m.triangles.empty()) set.parts.push_back(std::move(m));
    }
    for (unsigned c = 0; c < node->mNumChildren; ++c) walk(node->mChildren[c], X);
  };
  walk(scene->mRootNode, aiMatrix4x4());
  if (set.parts.empty() || set.num_triangles() == 0) {
    throw MeshError(Who(path, owner) + " has no triangles; a link's mesh must be a surface");
  }
  return set;
}

// What a file read as: a cell loads the same meshes several times (each
// robot's links, every station, the world, the clearance backends, the
// formation's envelope), and assimp's OBJ reader alone costs a 16 MB
// buffer cleared per file (the shipped meshes are glTF for that). Keyed by the path with the file's size and
// modification time, so a file changed on disk is read again.
struct MeshKey {
  std::string path;
  std::uintmax_t size = 0;
  std::filesystem::file_time_type mtime;
  bool operator<(const MeshKey& o) const { return std::tie(path, size, mtime) < std::tie(o.path, o.size, o.mtime); }
};

MeshSet CachedMeshFile(const std::string& path, const std::string& owner) {
  std::error_code ec;
  MeshKey key{path, std::filesystem::file_size(path, ec), std::filesystem::last_write_time(path, ec)};
  if (ec) return ReadMeshFile(path, owner);
  static std::mutex mutex;
  static std::map<MeshKey, MeshSet> cache;
  {
    const std::lock_guard<std::mutex> lock(mutex);
    const auto it = cache.find(key);
    if (it != cache.end()) return it->second;
  }
  MeshSet set = ReadMeshFile(path, owner);  // throws: nothing cached
  const std::lock_guard<std::mutex> lock(mutex);
  cache.emplace(std::move(key), set);
  return set;
}

}  // namespace

MeshSet LoadMeshSet(const std::string& path, const std::string& owner, const MeshRequirements& req) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw MeshError(Who(path, owner) + " does not exist; check the <mesh filename=...> (relative paths are "
                                       "relative to the URDF, package://NAME/... to a folder named NAME above it)");
  }
  MeshSet set = CachedMeshFile(path, owner);
  if (req.solid) {
    for (const auto& p : set.parts) {
      const double v = SignedVolume(p);
      const double extent = set.BoundingBox().sizes().maxCoeff();
      if (!(std::abs(v) > 1e-9 * std::max(extent * extent * extent, 1e-9))) {
        std::ostringstream os;
        os << Who(path, owner) << ": part '" << p.name << "' encloses no volume (" << v
           << " m^3); collision geometry must be closed solids";
        throw MeshError(os.str());
      }
    }
  }
  return set;
}

namespace {

// One triangle mesh for export: one vertex per face corner, each with its
// face's normal (from the winding): flat normals a viewer shades correctly.
// (Shared vertices without normals made assimp 5.2's OBJ exporter give a
// face the normal of a neighbour: sideways or inward.)
aiMesh* ExportMesh(const TriangleMesh& src, unsigned material) {
  auto* m = new aiMesh;
  m->mName = src.name;
  m->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  m->mMaterialIndex = material;
  m->mNumFaces = static_cast<unsigned>(src.triangles.size());
  m->mNumVertices = 3 * m->mNumFaces;
  m->mVertices = new aiVector3D[m->mNumVertices];
  m->mNormals = new aiVector3D[m->mNumVertices];
  m->mFaces = new aiFace[m->mNumFaces];
  for (unsigned f = 0; f < m->mNumFaces; ++f) {
    const Eigen::Vector3d& a = src.vertices[static_cast<size_t>(src.triangles[f](0))];
    const Eigen::Vector3d& b = src.vertices[static_cast<size_t>(src.triangles[f](1))];
    const Eigen::Vector3d& c = src.vertices[static_cast<size_t>(src.triangles[f](2))];
    Eigen::Vector3d normal = (b - a).cross(c - a);
    normal = normal.norm() > 0.0 ? Eigen::Vector3d(normal.normalized()) : Eigen::Vector3d::UnitZ();
    m->mFaces[f].mNumIndices = 3;
    m->mFaces[f].mIndices = new unsigned[3];
    const Eigen::Vector3d* corner[3] = {&a, &b, &c};
    for (unsigned k = 0; k < 3; ++k) {
      const unsigned v = 3 * f + k;
      const Eigen::Vector3d& p = *corner[k];
      m->mVertices[v] = aiVector3D(static_cast<ai_real>(p.x()), static_cast<ai_real>(p.y()), static_cast<ai_real>(p.z()));
      m->mNormals[v] = aiVector3D(static_cast<ai_real>(normal.x()), static_cast<ai_real>(normal.y()),
                                  static_cast<ai_real>(normal.z()));
      m->mFaces[f].mIndices[k] = v;
    }
  }
  return m;
}

aiMaterial* ExportMaterial(const std::string& name_text, const Eigen::Vector3d& rgb) {
  auto* mat = new aiMaterial;
  const aiString name(name_text);
  mat->AddProperty(&name, AI_MATKEY_NAME);
  const aiColor4D rgba(static_cast<float>(rgb.x()), static_cast<float>(rgb.y()), static_cast<float>(rgb.z()), 1.0f);
  mat->AddProperty(&rgba, 1, AI_MATKEY_COLOR_DIFFUSE);
  mat->AddProperty(&rgba, 1, AI_MATKEY_BASE_COLOR);
  return mat;
}

const char* ExportFormat(const std::string& path, bool animated) {
  const std::string ext = std::filesystem::path(path).extension().string();
  static const std::map<std::string, const char*> kFormats = {
      {".obj", "objnomtl"}, {".stl", "stlb"}, {".glb", "glb2"}, {".gltf", "gltf2"}, {".dae", "collada"}};
  const auto fmt = kFormats.find(ext);
  if (fmt == kFormats.end() || (animated && ext != ".glb" && ext != ".gltf")) {
    throw MeshError("cannot write '" + path + "': unknown extension '" + ext + "' (use " +
                    (animated ? ".glb or .gltf: an animation" : ".obj, .stl, .glb, .gltf, .dae") + ")");
  }
  return fmt->second;
}

void Export(const aiScene& scene, const char* format, const std::string& path) {
  Assimp::Exporter exporter;
  if (exporter.Export(&scene, format, path) != AI_SUCCESS) {
    throw MeshError("assimp could not write '" + path + "': " + exporter.GetErrorString());
  }
}

aiMatrix4x4 ToAi(const Eigen::Isometry3d& X) {
  const Eigen::Matrix4d M = X.matrix();
  aiMatrix4x4 A;
  for (unsigned r = 0; r < 4; ++r) {
    for (unsigned c = 0; c < 4; ++c) A[r][c] = static_cast<ai_real>(M(r, c));
  }
  return A;
}

}  // namespace

void WriteMeshes(const std::string& path, const std::vector<ColoredMesh>& parts) {
  const char* format = ExportFormat(path, false);
  // The exporter takes ownership-free access; the scene frees what it owns.
  aiScene scene;
  scene.mRootNode = new aiNode("safecell");
  const unsigned n = static_cast<unsigned>(parts.size());
  scene.mNumMeshes = n;
  scene.mMeshes = new aiMesh*[n];
  scene.mNumMaterials = n;
  scene.mMaterials = new aiMaterial*[n];
  scene.mRootNode->mNumChildren = n;
  scene.mRootNode->mChildren = new aiNode*[n];
  for (unsigned i = 0; i < n; ++i) {
    const TriangleMesh& src = parts[i].mesh;
    scene.mMeshes[i] = ExportMesh(src, i);
    scene.mMaterials[i] = ExportMaterial(src.name, parts[i].rgb);
    auto* node = new aiNode(src.name);
    node->mParent = scene.mRootNode;
    node->mNumMeshes = 1;
    node->mMeshes = new unsigned[1]{i};
    scene.mRootNode->mChildren[i] = node;
  }
  Export(scene, format, path);
}

void WriteAnimatedScene(const std::string& path, const std::vector<AnimatedBody>& bodies, const std::string& animation) {
  const char* format = ExportFormat(path, true);
  aiScene scene;
  scene.mRootNode = new aiNode("safecell");
  // z-up (the world) to y-up (glTF): a rotation of -90 degrees about x.
  scene.mRootNode->mTransformation = aiMatrix4x4(1, 0, 0, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 0, 0, 1);
  unsigned meshes = 0, channels = 0;
  for (const auto& b : bodies) {
    meshes += static_cast<unsigned>(b.parts.size());
    channels += b.t.empty() ? 0 : 1;
  }
  scene.mNumMeshes = scene.mNumMaterials = meshes;
  scene.mMeshes = new aiMesh*[meshes];
  scene.mMaterials = new aiMaterial*[meshes];
  const unsigned n = static_cast<unsigned>(bodies.size());
  scene.mRootNode->mNumChildren = n;
  scene.mRootNode->mChildren = new aiNode*[n];
  auto* anim = new aiAnimation;
  anim->mName = animation;
  anim->mTicksPerSecond = 1.0;  // key times in seconds
  anim->mNumChannels = channels;
  anim->mChannels = new aiNodeAnim*[channels];
  unsigned mesh = 0, channel = 0;
  double duration = 0.0;
  for (unsigned i = 0; i < n; ++i) {
    const AnimatedBody& b = bodies[i];
    auto* node = new aiNode(b.name);
    node->mParent = scene.mRootNode;
    node->mTransformation = ToAi(b.X_WB);
    node->mNumMeshes = static_cast<unsigned>(b.parts.size());
    node->mMeshes = new unsigned[node->mNumMeshes];
    for (unsigned k = 0; k < node->mNumMeshes; ++k) {
      scene.mMeshes[mesh] = ExportMesh(b.parts[k].mesh, mesh);
      scene.mMeshes[mesh]->mName = b.name + (b.parts.size() > 1 ? "/" + b.parts[k].mesh.name : "");
      scene.mMaterials[mesh] = ExportMaterial(scene.mMeshes[mesh]->mName.C_Str(), b.parts[k].rgb);
      node->mMeshes[k] = mesh++;
    }
    scene.mRootNode->mChildren[i] = node;
    if (b.t.empty()) continue;
    if (b.p_WB.size() != b.t.size() || b.q_WB.size() != b.t.size() ||
        (!b.visible.empty() && b.visible.size() != b.t.size())) {
      throw MeshError("cannot write '" + path + "': body '" + b.name + "' has keyframes of unequal lengths");
    }
    auto* ch = new aiNodeAnim;
    ch->mNodeName = b.name;
    const unsigned keys = static_cast<unsigned>(b.t.size());
    ch->mNumPositionKeys = ch->mNumRotationKeys = ch->mNumScalingKeys = keys;
    ch->mPositionKeys = new aiVectorKey[keys];
    ch->mRotationKeys = new aiQuatKey[keys];
    ch->mScalingKeys = new aiVectorKey[keys];
    for (unsigned k = 0; k < keys; ++k) {
      const Eigen::Vector3d& p = b.p_WB[k];
      const Eigen::Quaterniond& q = b.q_WB[k];
      const ai_real scale = b.visible.empty() || b.visible[k] ? 1 : 0;
      ch->mPositionKeys[k] = aiVectorKey(b.t[k], aiVector3D(static_cast<ai_real>(p.x()), static_cast<ai_real>(p.y()),
                                                            static_cast<ai_real>(p.z())));
      ch->mRotationKeys[k] = aiQuatKey(b.t[k], aiQuaternion(static_cast<ai_real>(q.w()), static_cast<ai_real>(q.x()),
                                                            static_cast<ai_real>(q.y()), static_cast<ai_real>(q.z())));
      ch->mScalingKeys[k] = aiVectorKey(b.t[k], aiVector3D(scale, scale, scale));
    }
    duration = std::max(duration, b.t.back());
    anim->mChannels[channel++] = ch;
  }
  anim->mDuration = duration;
  scene.mNumAnimations = 1;
  scene.mAnimations = new aiAnimation*[1]{anim};
  Export(scene, format, path);
}

long CountTrianglesInFile(const std::string& path) {
  try {
    CheckBinaryGltfFraming(path, "a read-back");  // a truncated export must not make assimp allocate what it declares
  } catch (const MeshError&) {
    return -1;
  }
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(path, aiProcess_Triangulate);
  if (!scene || !scene->mMeshes) return -1;
  long n = 0;
  for (unsigned i = 0; i < scene->mNumMeshes; ++i) n += static_cast<long>(scene->mMeshes[i]->mNumFaces);
  return n;
}

FaceNormalCheck CheckFaceNormals(const std::string& path) {
  FaceNormalCheck r;
  CheckBinaryGltfFraming(path, "the normals check");
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(path, aiProcess_Triangulate);  // the file's own normals, unjoined
  if (!scene) throw MeshError("'" + path + "' could not be read by assimp (" + importer.GetErrorString() + ")");
  const double cos_tol = std::cos(10.0 * M_PI / 180.0);
  for (unsigned i = 0; i < scene->mNumMeshes; ++i) {
    const aiMesh* m = scene->mMeshes[i];
    for (unsigned f = 0; f < m->mNumFaces; ++f) {
      const aiFace& face = m->mFaces[f];
      if (face.mNumIndices != 3) continue;
      ++r.faces;
      if (!m->mNormals) {
        ++r.without_normals;
        continue;
      }
      const aiVector3D a = m->mVertices[face.mIndices[0]], b = m->mVertices[face.mIndices[1]],
                       c = m->mVertices[face.mIndices[2]];
      aiVector3D n = (b - a) ^ (c - a);
      if (n.Length() == 0.0f) continue;  // degenerate: no winding to agree with
      n.Normalize();
      bool agrees = true;
      for (unsigned k = 0; k < 3; ++k) {
        aiVector3D vn = m->mNormals[face.mIndices[k]];
        if (vn.Length() == 0.0f || static_cast<double>(vn.Normalize() * n) < cos_tol) agrees = false;
      }
      r.disagreeing += agrees ? 0 : 1;
    }
  }
  return r;
}

}  // namespace safecell::twin
