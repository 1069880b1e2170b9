// `pif import FILE.rti|FILE.ptm --out DATASET.pif`: an RTI file of the ecosystem (CHI HSH `.rti`,
// HP LRGB `.ptm`) refitted to SH maps (sRGB code values, `.lp` light frame) and coded into a .pif
// dataset; prints the refit's PSNR against the file's model at held-out light directions.
#include <filesystem>
#include <ostream>

#include <nlohmann/json.hpp>

#include "apps/command.h"
#include "pif/io/pif_file.h"
#include "pif/io/ptm_file.h"
#include "pif/io/rti_file.h"
#include "pif/io/rti_import.h"
#include "pif/sh.h"

namespace pif {
namespace {

// Options of `pif import`.
struct ImportCommandOptions {
  std::string input;      // .rti or .ptm
  std::string out_path;   // the .pif to write
  int lmax = 4;           // highest SH band of the dataset
  double quality = 50.0;  // codec quality 1..100 (pif/codec.h)
  int threads = 2;        // worker threads

  bool Check(std::string* why) const {
    if (input.empty())
      return *why = "name the file: pif import FILE.rti|FILE.ptm --out D.pif", false;
    if (out_path.empty()) return *why = "give --out DATASET.pif", false;
    if (lmax < 0 || lmax > 8) return *why = "--lmax must be in [0, 8]", false;
    if (!(quality >= 1 && quality <= 100)) return *why = "--quality must be in [1, 100]", false;
    if (threads < 1) return *why = "--threads must be >= 1", false;
    return true;
  }
};

class ImportCommand : public Command {
 public:
  void AddOptions(OptionSet* app) override {
    app->add_option("file", o_.input, "an HSH .rti or LRGB .ptm file");
    app->add_option("--out", o_.out_path, "the .pif dataset to write");
    app->add_option("--lmax", o_.lmax, "highest SH band")->capture_default_str();
    app->add_option("--quality", o_.quality, "codec quality 1..100")->capture_default_str();
    app->add_option("--threads", o_.threads, "worker threads")->capture_default_str();
  }

  Status Run(CommandContext& ctx) override {
    std::string why;
    if (!o_.Check(&why)) return Status::InvalidInput(why);
    RtiImportOptions options;
    options.lmax = o_.lmax, options.threads = o_.threads;
    RtiImportResult r;
    Status s = Import(options, &r);
    if (!s.ok()) return s;
    CodecOptions codec;
    codec.quality = o_.quality;
    const std::vector<Eigen::Vector3d> test =
        RtiCapDirections(400, options.max_zenith_rad, 0.0);  // rate-control test lights
    const Eigen::MatrixXd test_basis =
        ShBasisMatrix(r.maps.lmax, test) * ShFromBasis(r.maps.basis, r.maps.lmax);
    CodecReport report;
    PifDataset ds =
        MakePifDataset(r.maps, ImportedPifHeader(r.maps), codec, &test_basis, nullptr, &report);
    ds.metadata_json = nlohmann::json{
        {"imported_from", std::filesystem::path(o_.input).filename().string()},
        {"refit_psnr_db",
         r.psnr_db}}.dump();
    if (!(s = WritePifFile(o_.out_path, ds)).ok()) return s;
    ctx.out << "wrote " << o_.out_path << " (" << r.maps.width() << "x" << r.maps.height()
            << ", SH lmax " << r.maps.lmax << ", refit PSNR " << r.psnr_db << " dB, codec PSNR "
            << report.psnr_db << " dB)\n";
    return Status::Ok();
  }

 private:
  // Reads the file by its extension and refits it.
  Status Import(const RtiImportOptions& options, RtiImportResult* r) const {
    const std::string ext = std::filesystem::path(o_.input).extension().string();
    if (ext == ".rti") {
      RtiHshImage hsh;
      Status s = ReadRtiFile(o_.input, &hsh);
      return s.ok() ? ImportHsh(hsh, options, r) : s;
    }
    if (ext == ".ptm") {
      PtmLrgbImage ptm;
      Status s = ReadPtmFile(o_.input, &ptm);
      return s.ok() ? ImportPtm(ptm, options, r) : s;
    }
    return Status::InvalidInput("'" + o_.input + "' must end in .rti or .ptm");
  }

  ImportCommandOptions o_;
};

}  // namespace

std::unique_ptr<Command> MakeImportCommand() { return std::make_unique<ImportCommand>(); }

}  // namespace pif
