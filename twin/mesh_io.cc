#include "twin/mesh_io.h"

#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <sstream>

namespace safecell::twin {
namespace {

std::string Who(const std::string& path, const std::string& owner) {
  return "mesh '" + path + "' (of " + owner + ")";
}

}  // namespace

MeshSet LoadMeshSet(const std::string& path, const std::string& owner, const MeshRequirements& req) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw MeshError(Who(path, owner) + " does not exist; check the <mesh filename=...> (relative paths are "
                                       "relative to the URDF, package://NAME/... to a folder named NAME above it)");
  }
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                                     aiProcess_SortByPType);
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

void WriteMeshes(const std::string& path, const std::vector<ColoredMesh>& parts) {
  const std::string ext = std::filesystem::path(path).extension().string();
  static const std::map<std::string, std::string> kFormats = {
      {".obj", "objnomtl"}, {".stl", "stlb"}, {".glb", "glb2"}, {".gltf", "gltf2"}, {".dae", "collada"}};
  const auto fmt = kFormats.find(ext);
  if (fmt == kFormats.end()) {
    throw MeshError("cannot write '" + path + "': unknown extension '" + ext + "' (use .obj, .stl, .glb, .gltf, .dae)");
  }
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
    auto* m = new aiMesh;
    m->mName = src.name;
    m->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
    m->mMaterialIndex = i;
    m->mNumVertices = static_cast<unsigned>(src.vertices.size());
    m->mVertices = new aiVector3D[m->mNumVertices];
    for (unsigned v = 0; v < m->mNumVertices; ++v) {
      const auto& p = src.vertices[v];
      m->mVertices[v] = aiVector3D(static_cast<ai_real>(p.x()), static_cast<ai_real>(p.y()), static_cast<ai_real>(p.z()));
    }
    m->mNumFaces = static_cast<unsigned>(src.triangles.size());
    m->mFaces = new aiFace[m->mNumFaces];
    for (unsigned f = 0; f < m->mNumFaces; ++f) {
      m->mFaces[f].mNumIndices = 3;
      m->mFaces[f].mIndices = new unsigned[3];
      for (int c = 0; c < 3; ++c) m->mFaces[f].mIndices[c] = static_cast<unsigned>(src.triangles[f](c));
    }
    scene.mMeshes[i] = m;
    auto* mat = new aiMaterial;
    const aiString name(src.name);
    mat->AddProperty(&name, AI_MATKEY_NAME);
    const aiColor4D rgba(static_cast<float>(parts[i].rgb.x()), static_cast<float>(parts[i].rgb.y()),
                         static_cast<float>(parts[i].rgb.z()), 1.0f);
    mat->AddProperty(&rgba, 1, AI_MATKEY_COLOR_DIFFUSE);
    mat->AddProperty(&rgba, 1, AI_MATKEY_BASE_COLOR);
    scene.mMaterials[i] = mat;
    auto* node = new aiNode(src.name);
    node->mParent = scene.mRootNode;
    node->mNumMeshes = 1;
    node->mMeshes = new unsigned[1]{i};
    scene.mRootNode->mChildren[i] = node;
  }
  Assimp::Exporter exporter;
  if (exporter.Export(&scene, fmt->second, path) != AI_SUCCESS) {
    throw MeshError("assimp could not write '" + path + "': " + exporter.GetErrorString());
  }
}

long CountTrianglesInFile(const std::string& path) {
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(path, aiProcess_Triangulate);
  if (!scene || !scene->mMeshes) return -1;
  long n = 0;
  for (unsigned i = 0; i < scene->mNumMeshes; ++i) n += static_cast<long>(scene->mMeshes[i]->mNumFaces);
  return n;
}

}  // namespace safecell::twin
