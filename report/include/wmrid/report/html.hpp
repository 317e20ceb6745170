// A small HTML report builder: one self-contained page (inline CSS, no scripts) with headings,
// paragraphs, tables and images referenced by relative path, so the folder can be opened from
// disk without a server.
#pragma once

#include <string>
#include <vector>

namespace wmrid::report {

class HtmlReport {
 public:
  explicit HtmlReport(std::string title);
  void Heading(const std::string& text, int level = 2);
  void Paragraph(const std::string& text);          // escaped
  void Note(const std::string& text);               // an emphasised remark box
  void List(const std::vector<std::string>& items);
  // A table; cells are escaped. `numeric_from` right-aligns the columns from that index on.
  void Table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows,
             const std::string& caption = "", std::size_t numeric_from = 1);
  void Preformatted(const std::string& text);
  void Image(const std::string& relative_path, const std::string& caption, int width_px = 0);
  std::string Render() const;

 private:
  std::string title_;
  std::string body_;
};

std::string EscapeHtml(const std::string& s);

}  // namespace wmrid::report
