// `pif export DATASET.pif --format exr|rti|ptm|relight|lp --out PATH`: a dataset for other tools:
// SH maps as OpenEXR, CHI's HSH `.rti` (RTIViewer), HP's LRGB `.ptm`, Relight's web folder
// (OpenLIME) or an ordinary RTI capture (relit PNGs + lights.lp). For rti/ptm/relight it prints the
// refit's PSNR against the dataset at held-out light directions (docs/formats.md).
#include <ostream>
#include <set>

#include "apps/command.h"
#include "dataset/lp_export.h"
#include "pif/io/exr_maps.h"
#include "pif/io/pif_file.h"
#include "pif/io/relight_folder.h"
#include "pif/io/rti_refit.h"

namespace pif {
namespace {

// Options of `pif export`.
struct ExportCommandOptions {
  std::string dataset;       // input .pif
  std::string format;        // exr | rti | ptm | relight | lp
  std::string out_path;      // file (exr, rti, ptm) or folder (relight, lp)
  int hsh_terms = 9;         // rti: 9 (RTIViewer-safe) or 16
  double exposure_ev = 0.0;  // linear datasets: gain 2^EV before the sRGB encoding
  int lights = 49;           // lp: relit images
  int jpeg_quality = 95;     // relight: JPEG quality of the planes
  int threads = 2;           // worker threads

  bool Check(std::string* why) const {
    static const std::set<std::string> formats = {"exr", "rti", "ptm", "relight", "lp"};
    if (dataset.empty()) return *why = "name the dataset: pif export DATASET.pif ...", false;
    if (!formats.count(format))
      return *why = "--format must be exr, rti, ptm, relight or lp", false;
    if (out_path.empty()) return *why = "give --out PATH", false;
    if (hsh_terms != 9 && hsh_terms != 16) return *why = "--hsh-terms must be 9 or 16", false;
    if (threads < 1) return *why = "--threads must be >= 1", false;
    return true;
  }
};

class ExportCommand : public Command {
 public:
  void AddOptions(OptionSet* app) override {
    app->add_option("dataset", o_.dataset, "dataset (.pif)");
    app->add_option("--format", o_.format, "exr, rti, ptm, relight (web folder) or lp (folder)");
    app->add_option("--out", o_.out_path, "output file (exr, rti, ptm) or new folder");
    app->add_option("--hsh-terms", o_.hsh_terms, "rti: HSH terms, 9 or 16")->capture_default_str();
    app->add_option("--exposure", o_.exposure_ev, "exposure (EV) before sRGB encoding")
        ->capture_default_str();
    app->add_option("--lights", o_.lights, "lp: relit images")->capture_default_str();
    app->add_option("--jpeg-quality", o_.jpeg_quality, "relight: JPEG quality")
        ->capture_default_str();
    app->add_option("--threads", o_.threads, "worker threads")->capture_default_str();
  }

  Status Run(CommandContext& ctx) override {
    std::string why;
    if (!o_.Check(&why)) return Status::InvalidInput(why);
    PifDataset ds;
    ShMaps maps;
    Status s = ReadAndDecodePifFile(o_.dataset, &ds, &maps, o_.threads);
    if (!s.ok()) return s;
    if (o_.format == "exr") return WriteExr(ctx, ds, maps);
    if (o_.format == "lp") return WriteLp(ctx, ds, maps);
    RtiRefitOptions refit;
    refit.exposure_ev = o_.exposure_ev;
    refit.rti_from_light = RtiFromLightFrame(ds.header.light_frame);
    refit.threads = o_.threads;
    const PifColourSpace space = ds.header.colour_space;
    if (o_.format == "ptm") return WritePtm(ctx, maps, space, refit);
    RtiHshImage hsh;
    const int terms = o_.format == "relight" ? kHshTerms9 : o_.hsh_terms;
    if (!(s = RefitHsh(maps, space, terms, refit, &hsh)).ok()) return s;
    s = o_.format == "rti" ? WriteRtiFile(o_.out_path, hsh)
                           : WriteRelightFolder(o_.out_path, hsh, Web());
    if (!s.ok()) return s;
    ctx.out << "wrote " << o_.out_path << " (HSH " << terms << " terms, refit PSNR "
            << HshRefitPsnrDb(maps, space, hsh, refit) << " dB at " << refit.test_dirs
            << " held-out lights)\n";
    return Status::Ok();
  }

 private:
  RelightFolderOptions Web() const {
    RelightFolderOptions web;
    web.jpeg_quality = o_.jpeg_quality;
    return web;
  }

  Status WriteExr(CommandContext& ctx, const PifDataset& ds, const ShMaps& maps) const {
    const std::map<std::string, std::string> attrs = {
        {"light_frame", PifLightFrameName(ds.header.light_frame)},
        {"colour_space", PifColourSpaceName(ds.header.colour_space)},
        {"units", PifUnitsName(ds.header.units)}};
    Status s = WriteShMapsExr(o_.out_path, maps, attrs);
    if (s.ok()) ctx.out << "wrote " << o_.out_path << " (" << maps.coeffs.planes() << " maps)\n";
    return s;
  }

  Status WriteLp(CommandContext& ctx, const PifDataset& ds, const ShMaps& maps) const {
    LpExportOptions lp;
    lp.lights = o_.lights, lp.exposure_ev = o_.exposure_ev, lp.threads = o_.threads;
    lp.rti_from_light = RtiFromLightFrame(ds.header.light_frame);
    Status s = WriteLpFolder(o_.out_path, maps, ds.header.colour_space, lp);
    if (s.ok()) ctx.out << "wrote " << o_.out_path << " (lights.lp + " << lp.lights << " PNGs)\n";
    return s;
  }

  Status WritePtm(CommandContext& ctx, const ShMaps& maps, PifColourSpace space,
                  const RtiRefitOptions& refit) const {
    PtmLrgbImage ptm;
    Status s = RefitPtm(maps, space, refit, &ptm);
    if (!s.ok() || !(s = WritePtmFile(o_.out_path, ptm)).ok()) return s;
    ctx.out << "wrote " << o_.out_path << " (PTM LRGB, refit PSNR "
            << PtmRefitPsnrDb(maps, space, ptm, refit) << " dB at " << refit.test_dirs
            << " held-out lights)\n";
    return Status::Ok();
  }

  ExportCommandOptions o_;
};

}  // namespace

std::unique_ptr<Command> MakeExportCommand() { return std::make_unique<ExportCommand>(); }

}  // namespace pif
