#include "phasebench/reports/plot.h"

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "phasebench/core/atomic_file.h"
#include "phasebench/core/error.h"

namespace phasebench::reports {
namespace fs = std::filesystem;

bool gnuplot_available() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

namespace {
std::string quote(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}
}  // namespace

void write_plot(const LinePlot& p, const fs::path& out, bool keep_sources) {
  if (!gnuplot_available()) throw Error("gnuplot is not installed (apt-get install gnuplot-nox); cannot write " + out.string());
  const std::string ext = out.extension().string();
  if (ext != ".svg" && ext != ".png") throw UsageError("plot " + out.string() + ": use .svg or .png");
  AtomicOutput atomic(out);
  fs::path dat = out;
  dat.replace_extension(".dat");
  fs::path gp = out;
  gp.replace_extension(".gp");
  std::ostringstream d;
  d.precision(10);
  for (std::size_t k = 0; k < p.series.size(); ++k) {
    d << "# " << p.series[k].title << "\n";
    for (std::size_t i = 0; i < p.series[k].x.size(); ++i) d << p.series[k].x[i] << " " << p.series[k].y[i] << "\n";
    d << "\n\n";
  }
  write_text_atomic(dat, d.str());
  std::ostringstream g;
  if (ext == ".svg")
    g << "set terminal svg size " << p.width << "," << p.height << " dynamic enhanced font 'Helvetica,13' background '#ffffff'\n";
  else
    g << "set terminal pngcairo size " << p.width << "," << p.height << " enhanced font 'Helvetica,11'\n";
  // Paths relative to the figure's folder, so the kept script re-makes the figure from there.
  g << "set output " << quote(atomic.temp_path().filename().string()) << "\n";
  g << "set title " << quote(p.title) << " noenhanced\nset xlabel " << quote(p.xlabel) << "\nset ylabel " << quote(p.ylabel) << "\n";
  g << "set grid\nset key outside right top noenhanced\n";
  if (p.logy) g << "set logscale y\n";
  if (p.ymax > p.ymin) g << "set yrange [" << p.ymin << ":" << p.ymax << "]\n";
  g << "plot ";
  for (std::size_t k = 0; k < p.series.size(); ++k)
    g << (k ? ", " : "") << quote(dat.filename().string()) << " index " << k << " using 1:2 with " << p.series[k].style
      << " lw 2 title " << quote(p.series[k].title);
  g << "\n";
  write_text_atomic(gp, g.str());
  const fs::path dir = out.parent_path().empty() ? fs::path(".") : out.parent_path();
  // gnuplot's messages go to a log beside the script, never to our stdout (which carries results).
  const fs::path log = gp.string() + ".log";
  const std::string cmd = "cd " + quote(dir.string()) + " && gnuplot " + quote(gp.filename().string()) + " > " + quote(log.filename().string()) + " 2>&1";
  if (std::system(cmd.c_str()) != 0) {
    std::string why = read_text_file(log);
    if (why.size() > 400) why = why.substr(0, 400) + "...";
    throw Error("gnuplot failed on " + gp.string() + ": " + why);
  }
  {
    std::error_code ec;
    fs::remove(log, ec);
  }
  atomic.commit();
  if (!keep_sources) {
    std::error_code ec;
    fs::remove(dat, ec);
    fs::remove(gp, ec);
  } else {
    // Point the kept script at the final file name.
    std::string s = g.str();
    const std::string tmp = atomic.temp_path().filename().string();
    auto pos = s.find(tmp);
    if (pos != std::string::npos) s.replace(pos, tmp.size(), out.filename().string());
    write_text_atomic(gp, s);
  }
}

}  // namespace phasebench::reports
