#include "wmrid/report/html.hpp"

#include <sstream>

namespace wmrid::report {

std::string EscapeHtml(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

HtmlReport::HtmlReport(std::string title) : title_(std::move(title)) {}

void HtmlReport::Heading(const std::string& text, int level) {
  const std::string h = "h" + std::to_string(level < 1 ? 1 : level > 4 ? 4 : level);
  body_ += "<" + h + ">" + EscapeHtml(text) + "</" + h + ">\n";
}

void HtmlReport::Paragraph(const std::string& text) { body_ += "<p>" + EscapeHtml(text) + "</p>\n"; }

void HtmlReport::Note(const std::string& text) { body_ += "<div class=\"note\">" + EscapeHtml(text) + "</div>\n"; }

void HtmlReport::List(const std::vector<std::string>& items) {
  body_ += "<ul>\n";
  for (const auto& i : items) body_ += "<li>" + EscapeHtml(i) + "</li>\n";
  body_ += "</ul>\n";
}

void HtmlReport::Table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows,
                       const std::string& caption, std::size_t numeric_from) {
  std::ostringstream os;
  os << "<table>\n";
  if (!caption.empty()) os << "<caption>" << EscapeHtml(caption) << "</caption>\n";
  os << "<thead><tr>";
  for (const auto& h : header) os << "<th>" << EscapeHtml(h) << "</th>";
  os << "</tr></thead>\n<tbody>\n";
  for (const auto& r : rows) {
    os << "<tr>";
    for (std::size_t i = 0; i < r.size(); ++i)
      os << (i >= numeric_from ? "<td class=\"num\">" : "<td>") << EscapeHtml(r[i]) << "</td>";
    os << "</tr>\n";
  }
  os << "</tbody></table>\n";
  body_ += os.str();
}

void HtmlReport::Preformatted(const std::string& text) { body_ += "<pre>" + EscapeHtml(text) + "</pre>\n"; }

void HtmlReport::Image(const std::string& path, const std::string& caption, int width_px) {
  std::ostringstream os;
  os << "<figure><img src=\"" << EscapeHtml(path) << "\" alt=\"" << EscapeHtml(caption) << "\"";
  if (width_px > 0) os << " width=\"" << width_px << "\"";
  os << "><figcaption>" << EscapeHtml(caption) << "</figcaption></figure>\n";
  body_ += os.str();
}

std::string HtmlReport::Render() const {
  std::ostringstream os;
  os << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" << EscapeHtml(title_)
     << "</title>\n<style>\n"
        "body{font-family:system-ui,-apple-system,'Segoe UI',Roboto,sans-serif;max-width:1150px;margin:2em auto;"
        "padding:0 1.2em;color:#222;line-height:1.45}\n"
        "h1{border-bottom:2px solid #0072b2;padding-bottom:.2em}h2{margin-top:2em;border-bottom:1px solid #ccc}\n"
        "table{border-collapse:collapse;margin:1em 0;font-size:.9em}caption{text-align:left;font-weight:600;"
        "padding:.3em 0}\nth,td{border:1px solid #ccc;padding:.25em .6em}th{background:#f0f4f8}"
        "td.num{text-align:right;font-variant-numeric:tabular-nums}\ntr:nth-child(even) td{background:#fafafa}\n"
        "figure{margin:1em 0}img{max-width:100%;border:1px solid #ddd}figcaption{font-size:.85em;color:#555}\n"
        ".note{background:#fff8e1;border-left:4px solid #e69f00;padding:.6em 1em;margin:1em 0}\n"
        "pre{background:#f6f6f6;padding:.8em;overflow-x:auto;font-size:.8em}\n"
        "</style>\n</head>\n<body>\n<h1>"
     << EscapeHtml(title_) << "</h1>\n"
     << body_ << "</body>\n</html>\n";
  return os.str();
}

}  // namespace wmrid::report
