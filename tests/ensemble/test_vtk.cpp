// Contact-network snapshots for ParaView (issue 37, item 1; docs/DATABASE.md, "VTK snapshots"):
// the smoke study with vtk/strains, every snapshot read by code independent of sdem's writer,
// Python's own XML and base64 decoders, and, where ParaView is installed, ParaView's (VTK's) XML
// reader under pvpython; the contacts in reach and their cases against the database's records at
// those strains; and scripts/paraview/contact-cases.py rendering the paper's Fig. 15 view to a PNG.
#include "tests/cli_support.hpp"

#include <nlohmann/json.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

using namespace sdem;
using nlohmann::json;

namespace {

// The checker, run by python3 (READER=own) or pvpython (READER=vtk): every snapshot of every
// realisation against the records at its strain. Prints the number of snapshots checked.
const char* kCheck = R"PY(
import base64, glob, json, math, os, re, sqlite3, struct, sys
import xml.etree.ElementTree as ET
reader, db, vtk = sys.argv[1], sys.argv[2], sys.argv[3]
TYPES = {"Float64": "d", "Int64": "q", "Int32": "i", "UInt8": "B"}

def own(path):
    # Python's XML parser and base64: each binary array is a base64 UInt64 byte count, then the data.
    root = ET.parse(path).getroot()
    piece = root.find("PolyData/Piece")
    out = {"points": int(piece.get("NumberOfPoints")),
           "lines": int(piece.get("NumberOfLines")), "verts": int(piece.get("NumberOfVerts")), "arrays": {}}
    for where in ("PointData", "CellData", "Points"):
        for a in piece.find(where):
            text = a.text.strip()
            count = struct.unpack("<Q", base64.b64decode(text[:12]))[0]
            raw = base64.b64decode(text[12:])
            assert len(raw) == count, (path, a.get("Name"))
            code = TYPES[a.get("type")]
            values = struct.unpack("<%d%s" % (count // struct.calcsize(code), code), raw)
            comps = int(a.get("NumberOfComponents"))
            out["arrays"][a.get("Name")] = [values[i * comps:(i + 1) * comps] if comps > 1 else values[i]
                                            for i in range(len(values) // comps)]
    return out

def with_vtk(path):
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
    r = vtkXMLPolyDataReader(); r.SetFileName(path); r.Update()
    d = r.GetOutput()
    out = {"points": d.GetNumberOfPoints(), "lines": d.GetNumberOfLines(), "verts": d.GetNumberOfVerts(), "arrays": {}}
    for data in (d.GetPointData(), d.GetCellData()):
        for i in range(data.GetNumberOfArrays()):
            a = data.GetArray(i)
            c = a.GetNumberOfComponents()
            out["arrays"][a.GetName()] = [a.GetTuple(j) if c > 1 else a.GetTuple1(j) for j in range(a.GetNumberOfTuples())]
    pts = d.GetPoints()
    out["arrays"]["Points"] = [pts.GetPoint(j) for j in range(d.GetNumberOfPoints())]
    return out

read = own if reader == "own" else with_vtk
con = sqlite3.connect(db)
n = con.execute("SELECT count FROM (SELECT json_extract(spec, '$.particles.count') AS count FROM study)").fetchone()[0]
CONTACT = ["contact_id", "first", "second", "normal_force", "tangential_force", "overlap", "delta_over_sigma",
           "law_case", "carries_force", "sliding"]
checked = across = 0
for pvd in sorted(glob.glob(os.path.join(vtk, "*.pvd"))):
    c, r = map(int, re.match(r"case(\d+)_rep(\d+)\.pvd", os.path.basename(pvd)).groups())
    sets = ET.parse(pvd).getroot().findall("Collection/DataSet")
    stems = sorted({d.get("file").rsplit("_", 1)[0] for d in sets})
    assert len(sets) == 4 * len(stems) and len(stems) == 2, pvd
    for stem in stems:
        strain = float(stem.rsplit("_", 1)[1])
        stage = 0 if "_isotropic_" in stem else 1
        rec = dict(con.execute("SELECT quantity, value FROM records WHERE case_index=? AND replicate=? AND stage=? "
                               "AND abs(x-?)<1e-9", (c, r, stage, strain)).fetchall())
        sph = read(os.path.join(vtk, stem + "_spheres.vtp"))
        assert sph["points"] == n and sph["verts"] == n
        for name, comps in (("id", 1), ("radius", 1), ("roughness", 1), ("velocity", 3), ("force", 3)):
            assert len(sph["arrays"][name]) == n, (stem, name)
        con_ = read(os.path.join(vtk, stem + "_contacts.vtp"))
        segments = con_["lines"]
        assert con_["points"] == 2 * segments
        for name in CONTACT:
            assert len(con_["arrays"][name]) == segments, (stem, name)
        ids = con_["arrays"]["contact_id"]
        distinct = sorted(set(ids))
        # The contacts in reach, as the record counts them: Z = 2 C / N.
        assert len(distinct) == round(rec["coordination"] * n / 2), (stem, len(distinct), rec["coordination"])
        # Per case of the law, the shares the database stores.
        case_of = {}
        for i, k in zip(ids, con_["arrays"]["law_case"]):
            case_of.setdefault(int(i), int(k))
            assert case_of[int(i)] == int(k)
        for k, q in ((1, "case_I_share"), (2, "case_II_share"), (3, "case_III_share")):
            share = sum(1 for v in case_of.values() if v == k) / max(len(case_of), 1)
            assert abs(share - rec[q]) < 1e-12, (stem, q, share, rec[q])
        # A contact across a periodic boundary: two segments, each ending on the cell's boundary.
        pts = con_["arrays"]["Points"]
        cell = read(os.path.join(vtk, stem + "_cell.vtp"))
        assert cell["lines"] == 12
        cp = cell["arrays"]["Points"]
        lo = [min(p[a] for p in cp) for a in range(3)]; hi = [max(p[a] for p in cp) for a in range(3)]
        twice = [i for i in distinct if ids.count(i) == 2]
        across += len(twice)
        assert all(ids.count(i) <= 2 for i in distinct)
        for i in twice[:50]:
            for s in [j for j, v in enumerate(ids) if v == i]:
                end = pts[2 * s + 1]
                assert any(abs(end[a] - lo[a]) < 1e-9 or abs(end[a] - hi[a]) < 1e-9 for a in range(3)), (stem, i, end)
        sigma_zero = all(v == 0.0 for v in sph["arrays"]["roughness"])
        dos = con_["arrays"]["delta_over_sigma"]
        assert all(math.isnan(v) for v in dos) if sigma_zero else not any(math.isnan(v) for v in dos)
        walls = read(os.path.join(vtk, stem + "_walls.vtp"))
        for name in CONTACT[:2] + ["wall"] + CONTACT[3:]:
            assert len(walls["arrays"][name]) == walls["lines"], (stem, name)
        checked += 1
print(checked, "snapshots,", across, "contacts across a periodic boundary")
)PY";

// The smoke study's realisations with snapshots after preparation and at 1 % strain.
std::string make_snapshots(const std::string& dir) {
  std::ifstream in(SDEM_SOURCE_DIR "/studies/smoke.json");
  json doc = json::parse(in);
  doc["realisations"] = 1;
  doc["vtk"] = {{"strains", {0.0, 0.01}}, {"directory", dir + "/vtk"}};
  doc.erase("database");
  std::ofstream(dir + "/smoke.json") << doc.dump(2);
  std::ofstream(dir + "/check.py") << kCheck;
  const test::CliResult r = test::run_sdem("run " + dir + "/smoke.json --db " + dir + "/smoke.db --quiet");
  INFO(r.out);
  REQUIRE(r.code == 0);
  return dir + "/smoke.db";
}

}  // namespace

TEST_CASE("Contact snapshots read by independent XML and base64 code match the records at their strains",
          "[vtk][ensemble]") {
  const std::string dir = test::scratch_dir("vtk", "own");
  const std::string db = make_snapshots(dir);
  const test::CliResult r =
      test::run_shell("/usr/bin/python3 " + dir + "/check.py own " + db + " " + dir + "/vtk 2>&1");
  INFO(r.out);
  REQUIRE(r.code == 0);
  CHECK_THAT(r.out, Catch::StartsWith("4 snapshots"));      // 2 cases x 1 realisation x 2 strains
  CHECK(std::stoi(r.out.substr(r.out.find(',') + 1)) > 0);  // the two-segment drawing was exercised
}

TEST_CASE("ParaView's own XML reader reads every contact snapshot and it matches the records",
          "[vtk][paraview][slow]") {
  if (test::run_shell("command -v pvpython >/dev/null").code != 0) {
    test::skip("ParaView (pvpython) is not installed (scripts/install-deps --paraview installs it)");
    return;
  }
  const std::string dir = test::scratch_dir("vtk", "paraview");
  const std::string db = make_snapshots(dir);
  const test::CliResult r = test::run_shell("pvpython " + dir + "/check.py vtk " + db + " " + dir + "/vtk 2>&1");
  INFO(r.out);
  REQUIRE(r.code == 0);
  CHECK_THAT(r.out, Catch::Contains("4 snapshots"));
}

namespace {

// A command under a virtual X server of its own (xvfb-run picks a free display), with `env` set;
// the server's own messages go to `log`.
test::CliResult under_xvfb(const std::string& env, const std::string& command, const std::string& log) {
  std::string line = env;
  line += " xvfb-run -a -e ";
  line += log;
  line += " -s '-screen 0 1280x1024x24' ";
  line += command;
  line += " 2>&1";
  return test::run_shell(line);
}

std::string text_of(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST_CASE("contact-cases.py renders the Fig. 15 view of a snapshot to a PNG", "[vtk][paraview][slow]") {
  if (test::run_shell("command -v pvpython >/dev/null && command -v xvfb-run >/dev/null && "
                      "command -v glxinfo >/dev/null")
          .code != 0) {
    test::skip("ParaView (pvpython), xvfb-run or glxinfo is not installed (scripts/install-deps --paraview)");
    return;
  }
  const std::string dir = test::scratch_dir("vtk", "render");
  make_snapshots(dir);
  // ParaView 5.11 renders through GLX only, so the virtual X server must serve OpenGL: glxinfo asks
  // it first, with Mesa's default software driver (llvmpipe) and then with softpipe, which needs no
  // machine code generated at run time. A server that serves none is this machine's limit, not the
  // script's: the test is then skipped, with what the server and glxinfo said.
  const std::string log = dir + "/xvfb.log";
  std::string env;
  std::string why;
  bool served = false;
  for (const std::string candidate : {"", "GALLIUM_DRIVER=softpipe"}) {
    const test::CliResult gl = under_xvfb(candidate, "glxinfo -B", log);
    if (gl.code == 0 && gl.out.find("OpenGL version string") != std::string::npos) {
      env = candidate;
      served = true;
      break;
    }
    why += "[" + (candidate.empty() ? std::string("llvmpipe") : candidate) + "] glxinfo: " + gl.out +
           " Xvfb: " + text_of(log) + " ";
  }
  if (!served) {
    std::replace(why.begin(), why.end(), '\n', ' ');  // one line: scripts/run-tests prints it after CTest's summary
    test::skip("the virtual X server serves no OpenGL here, so nothing can render: " + why);
    return;
  }
  const std::string png = dir + "/fig15.png";
  std::string script = "pvpython " SDEM_SOURCE_DIR "/scripts/paraview/contact-cases.py ";
  script += dir + "/vtk/case1_rep0_oedometer_0.0100 " + png;
  test::CliResult shot = under_xvfb(env, script, log);
  // VTK's own X window failing on a server that glxinfo found serving OpenGL (VTK asks for more:
  // a double-buffered config with depth and stencil) is the server's limit too: once more with
  // softpipe, then skipped with what VTK said. A fault of the script shows as Python's traceback.
  const auto window_failed = [](const test::CliResult& r) {
    return r.code != 0 && r.out.find("vtkXOpenGLRenderWindow") != std::string::npos &&
           r.out.find("Traceback") == std::string::npos;
  };
  if (window_failed(shot) && env.empty()) shot = under_xvfb("GALLIUM_DRIVER=softpipe", script, log);
  if (window_failed(shot)) {
    std::string said = shot.out + " Xvfb: " + text_of(log);
    std::replace(said.begin(), said.end(), '\n', ' ');
    test::skip("VTK could not open an OpenGL window on the virtual X server here: " + said);
    return;
  }
  INFO(shot.out);
  INFO("Xvfb: " << text_of(log));
  REQUIRE(shot.code == 0);
  REQUIRE(std::filesystem::exists(png));
  CHECK(std::filesystem::file_size(png) > 10000);
  std::ifstream f(png, std::ios::binary);
  char magic[4] = {};
  f.read(magic, 4);
  CHECK(std::string(magic + 1, 3) == "PNG");
}
