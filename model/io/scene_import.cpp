#include "io/scene_import.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <unordered_map>

#include "errors.h"
#include "io/atomic_file.h"
#include "io/byte_cursor.h"
#include "io/scene_stream.h"

extern char** environ;

namespace drapery {

namespace {

namespace ss = scene_stream;

// The reader's messages on standard error are kept up to this size (progress lines included).
constexpr size_t kMaxMessages = 64 << 10;

std::string signalName(int sig) {
    switch (sig) {
        case SIGSEGV:
            return "a segmentation fault";
        case SIGABRT:
            return "an abort";
        case SIGBUS:
            return "a bus error";
        case SIGFPE:
            return "an arithmetic fault";
        case SIGILL:
            return "an illegal instruction";
        default:
            return std::string("signal ") + std::to_string(sig);
    }
}

// A child process's pipes, closed on every path out.
struct Fd {
    int fd = -1;
    ~Fd() { reset(); }
    void reset() {
        if (fd >= 0) ::close(fd);
        fd = -1;
    }
};

// Exactly-equal positions as one vertex, for telling a closed body from an open garment piece
// (assimp splits vertices along texture seams; the positions there are bit-identical).
bool isClosed(const PolygonSoup& soup) {
    struct Hash {
        size_t operator()(const Vec3& p) const {
            uint64_t h = 1469598103934665603ull;
            for (int k = 0; k < 3; ++k) {
                uint64_t bits;
                std::memcpy(&bits, &p[k], 8);
                h = (h ^ bits) * 1099511628211ull;
            }
            return size_t(h);
        }
    };
    std::unordered_map<Vec3, uint32_t, Hash> ids;
    ids.reserve(soup.points.size());
    std::vector<uint32_t> id(soup.points.size());
    for (size_t i = 0; i < soup.points.size(); ++i)
        id[i] = ids.emplace(soup.points[i], uint32_t(ids.size())).first->second;
    std::vector<uint64_t> edges;
    edges.reserve(soup.corners.size());
    for (size_t f = 0; f < soup.faceCount(); ++f) {
        const auto c = soup.face(f);
        for (size_t k = 0; k < c.size(); ++k) {
            uint32_t a = id[size_t(c[k])], b = id[size_t(c[(k + 1) % c.size()])];
            if (a == b) continue;
            if (a > b) std::swap(a, b);
            edges.push_back(uint64_t(a) << 32 | b);
        }
    }
    if (edges.empty()) return false;
    std::sort(edges.begin(), edges.end());
    for (size_t i = 0; i < edges.size();) {
        size_t j = i;
        while (j < edges.size() && edges[j] == edges[i]) ++j;
        if (j - i != 2) return false;
        i = j;
    }
    return true;
}

std::string readString(ByteCursor& in, const char* what) {
    const uint64_t n = in.unsignedInt(4, what);
    if (n > 4096) in.fail(std::string(what) + " of " + std::to_string(n) + " bytes");
    in.need(n, what);
    std::string s(size_t(n), '\0');
    for (auto& c : s) c = char(in.unsignedInt(1, what));
    return s;
}

}  // namespace

size_t Scene::triangleCount() const {
    size_t n = 0;
    for (const SceneMesh& m : meshes) n += m.soup.faceCount();
    return n;
}

const std::vector<std::string>& sceneExtensions() {
    static const std::vector<std::string> exts{".gltf", ".glb", ".fbx", ".dae"};
    return exts;
}

bool isSceneFile(const std::string& path) {
    const auto& exts = sceneExtensions();
    return std::find(exts.begin(), exts.end(), lowerExtension(path)) != exts.end();
}

std::string sceneReaderPath() {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (const char* env = std::getenv("DRAPERY_SCENE_READER"); env && *env) return env;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (ec) return {};
    for (const fs::path& candidate :
         {exe.parent_path() / "drapery-scene-reader",
          exe.parent_path() / ".." / "libexec" / "drapery" / "drapery-scene-reader"})
        if (fs::is_regular_file(candidate, ec) && ::access(candidate.c_str(), X_OK) == 0)
            return candidate.string();
    return {};
}

Scene parseSceneStream(std::string_view bytes, const std::string& path) {
    const std::string what = path + " (as the scene reader passed it on)";
    ByteCursor in(bytes, what);
    in.need(sizeof ss::kMagic, "the header");
    if (bytes.substr(0, sizeof ss::kMagic) != std::string_view(ss::kMagic, sizeof ss::kMagic))
        in.fail("not a scene stream");
    in.skip(sizeof ss::kMagic, "the header");
    Scene scene;
    scene.format = readString(in, "the format name");
    scene.up = readString(in, "the up axis");
    scene.metresPerUnit = in.real(8, "the unit");
    if (!(scene.metresPerUnit >= 0 && scene.metresPerUnit < 1e6)) scene.metresPerUnit = 0;
    const uint64_t meshes = in.unsignedInt(4, "the mesh count");
    // Each mesh takes at least its name's count and three counts.
    if (meshes > in.left() / 13) in.fail(std::to_string(meshes) + " meshes in too few bytes");
    scene.meshes.resize(size_t(meshes));
    for (SceneMesh& m : scene.meshes) {
        m.name = readString(in, "a mesh name");
        const uint64_t nv = in.unsignedInt(4, "a vertex count");
        const uint64_t nt = in.unsignedInt(4, "a triangle count");
        const uint64_t uv = in.unsignedInt(1, "the texture flag");
        if (uv > 1) in.fail("a texture flag of " + std::to_string(uv));
        const uint64_t size = nv * 24 + (uv ? nv * 8 : 0) + nt * 12;
        in.need(size, ("mesh '" + m.name + "'").c_str());
        m.soup.points.resize(size_t(nv));
        for (Vec3& p : m.soup.points)
            for (int k = 0; k < 3; ++k) p[k] = in.real(8, "a vertex");
        if (uv) {
            m.uvs.resize(size_t(nv));
            for (auto& t : m.uvs)
                for (float& c : t) c = float(in.real(4, "texture coordinates"));
        }
        m.soup.reserveFaces(size_t(nt));
        for (uint64_t t = 0; t < nt; ++t) {
            int64_t c[3];
            for (auto& i : c) {
                i = int64_t(in.unsignedInt(4, "a triangle"));
                if (uint64_t(i) >= nv)
                    in.fail("a triangle of mesh '" + m.name + "' refers to vertex " +
                            std::to_string(i) + " of " + std::to_string(nv));
            }
            m.soup.addFace({c[0], c[1], c[2]});
        }
        m.closed = isClosed(m.soup);
    }
    in.need(sizeof ss::kEnd, "the end mark");
    if (bytes.substr(in.position(), sizeof ss::kEnd) != std::string_view(ss::kEnd, sizeof ss::kEnd))
        in.fail("no end mark after the last mesh");
    in.skip(sizeof ss::kEnd, "the end mark");
    if (!in.atEnd()) in.fail(std::to_string(in.left()) + " bytes after the end mark");
    return scene;
}

Scene readScene(const std::string& path, const ImportProgress& progress) {
    const uint64_t size = checkedMeshFileSize(path);
    if (!isSceneFile(path)) throw FileFormatError(path + ": not a glTF, FBX or COLLADA file");
    const std::string reader = sceneReaderPath();
    if (reader.empty())
        throw DraperyError("cannot read " + path +
                           ": Drapery's scene reader (drapery-scene-reader) is not installed next "
                           "to it; reinstall Drapery");

    // Limits: memory 64 times the file (at least 1 GB, at most three quarters of the machine;
    // a 100k-face FBX takes 85 MB), CPU a minute plus a second per megabyte.
    const uint64_t fileMb = size >> 20;
    const uint64_t ramMb =
        uint64_t(sysconf(_SC_PHYS_PAGES)) * uint64_t(sysconf(_SC_PAGESIZE)) >> 20;
    const uint64_t memoryMb = std::min(std::max<uint64_t>(1024, 64 * fileMb), ramMb * 3 / 4);
    const uint64_t cpuSeconds = 60 + fileMb;
    const std::string memoryArg = std::to_string(memoryMb), cpuArg = std::to_string(cpuSeconds);

    int outPipe[2], errPipe[2];
    if (::pipe2(outPipe, O_CLOEXEC) != 0)
        throw DraperyError("cannot start the scene reader: no pipe");
    Fd outRead{outPipe[0]}, outWrite{outPipe[1]};
    if (::pipe2(errPipe, O_CLOEXEC) != 0)
        throw DraperyError("cannot start the scene reader: no pipe");
    Fd errRead{errPipe[0]}, errWrite{errPipe[1]};
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_adddup2(&actions, outWrite.fd, 1);
    posix_spawn_file_actions_adddup2(&actions, errWrite.fd, 2);
    std::vector<std::string> args{reader,    path,          "--max-memory-mb",
                                  memoryArg, "--max-cpu-s", cpuArg};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid = 0;
    const int spawned = posix_spawn(&pid, reader.c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (spawned != 0)
        throw DraperyError("cannot start the scene reader " + reader + " (" +
                           std::strerror(spawned) + ")");
    outWrite.reset();
    errWrite.reset();

    // Stops the reader on every way out that is not its own end.
    struct Child {
        pid_t pid;
        int status = 0;
        bool reaped = false;
        void wait() {
            while (!reaped) {
                if (::waitpid(pid, &status, 0) == pid || errno != EINTR) reaped = true;
            }
        }
        ~Child() {
            if (!reaped) {
                ::kill(pid, SIGKILL);
                wait();
            }
        }
    } child{pid};

    // Its output holds at most what 2 GB of mesh could: 200 M vertices with texture coordinates.
    const uint64_t maxOutput = uint64_t(16) << 30;
    std::string out, messages, line;
    double reported = -1;
    pollfd fds[2] = {{outRead.fd, POLLIN, 0}, {errRead.fd, POLLIN, 0}};
    std::vector<char> chunk(1 << 16);
    while (fds[0].fd >= 0 || fds[1].fd >= 0) {
        const int ready = ::poll(fds, 2, 100);
        if (ready < 0 && errno != EINTR) throw DraperyError("lost the scene reader (poll failed)");
        if (progress && !progress(std::max(0.0, reported))) throw OperationCancelled();
        for (int k = 0; k < 2; ++k) {
            if (fds[k].fd < 0 || !(fds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
            const ssize_t n = ::read(fds[k].fd, chunk.data(), chunk.size());
            if (n < 0 && errno == EINTR) continue;
            if (n <= 0) {
                fds[k].fd = -1;
                continue;
            }
            if (k == 0) {
                if (out.size() + size_t(n) > maxOutput)
                    throw FileFormatError(path + ": the scene reader wrote more than 16 GB");
                out.append(chunk.data(), size_t(n));
                continue;
            }
            for (ssize_t i = 0; i < n; ++i) {
                if (chunk[size_t(i)] != '\n') {
                    if (line.size() < 4096) line += chunk[size_t(i)];
                    continue;
                }
                if (line.rfind("progress ", 0) == 0) {
                    const double f = std::atof(line.c_str() + 9);
                    if (f >= 0 && f <= 1) reported = f;
                } else if (messages.size() < kMaxMessages) {
                    messages += line + "\n";
                }
                line.clear();
            }
        }
    }
    child.wait();
    if (!line.empty() && messages.size() < kMaxMessages) messages += line;
    std::string refusal;
    for (size_t at = 0; at < messages.size();) {
        const size_t end = std::min(messages.find('\n', at), messages.size());
        if (messages.compare(at, 6, "error ") == 0) refusal = messages.substr(at + 6, end - at - 6);
        at = end + 1;
    }
    const int status = child.status;
    if (WIFSIGNALED(status)) {
        const int sig = WTERMSIG(status);
        if (sig == SIGXCPU || sig == SIGKILL)
            throw FileFormatError(path + ": reading it took more than " + cpuArg +
                                  " s of CPU time, and was stopped (a hostile or damaged file?)");
        throw FileFormatError(path + ": assimp, the library that reads " + lowerExtension(path) +
                              " files, crashed on it (" + signalName(sig) +
                              "); the file is damaged or uses what it cannot " + "read");
    }
    if (WIFEXITED(status) && WEXITSTATUS(status) == ss::kRefused)
        throw FileFormatError(path + ": " + (refusal.empty() ? "refused by assimp" : refusal));
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
        throw FileFormatError(path + ": the scene reader ended with status " +
                              std::to_string(WEXITSTATUS(status)) +
                              (refusal.empty() ? std::string() : " (" + refusal + ")"));
    if (progress && !progress(1)) throw OperationCancelled();
    return parseSceneStream(out, path);
}

std::vector<MeshRole> guessRoles(const Scene& scene) {
    std::vector<MeshRole> roles;
    bool cloth = false;
    for (const SceneMesh& m : scene.meshes) {
        roles.push_back(m.closed ? MeshRole::Body : MeshRole::Cloth);
        cloth = cloth || !m.closed;
    }
    if (!cloth) std::fill(roles.begin(), roles.end(), MeshRole::Cloth);
    return roles;
}

PolygonSoup mergedSoup(const Scene& scene, const std::vector<MeshRole>& roles, MeshRole role) {
    PolygonSoup soup;
    size_t points = 0, faces = 0;
    for (size_t i = 0; i < scene.meshes.size() && i < roles.size(); ++i)
        if (roles[i] == role) {
            points += scene.meshes[i].soup.points.size();
            faces += scene.meshes[i].soup.faceCount();
        }
    soup.points.reserve(points);
    soup.reserveFaces(faces);
    for (size_t i = 0; i < scene.meshes.size() && i < roles.size(); ++i) {
        if (roles[i] != role) continue;
        const PolygonSoup& m = scene.meshes[i].soup;
        const int64_t offset = int64_t(soup.points.size());
        soup.points.insert(soup.points.end(), m.points.begin(), m.points.end());
        for (int64_t c : m.corners) soup.corners.push_back(c + offset);
        for (size_t f = 1; f < m.faceStart.size(); ++f)
            soup.faceStart.push_back(soup.faceStart.back() + (m.faceStart[f] - m.faceStart[f - 1]));
    }
    return soup;
}

}  // namespace drapery
