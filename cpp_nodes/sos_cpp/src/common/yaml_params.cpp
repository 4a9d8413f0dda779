#include "sos_cpp/yaml_params.h"

#include <opencv2/core.hpp>
#include <ros/package.h>

#include <fstream>
#include <sstream>

namespace sos {

namespace {

// OpenCV keeps "value  # comment" as the string "value  # comment": drop comments first (a '#'
// at the start of a line or after a blank, outside quotes).
std::string withoutComments(std::istream& in) {
  std::string out, line;
  while (std::getline(in, line)) {
    char quote = 0;
    for (size_t i = 0; i < line.size(); ++i) {
      const char c = line[i];
      if (quote) {
        if (c == quote) quote = 0;
      } else if (c == '"' || c == '\'') {
        quote = c;
      } else if (c == '#' && (i == 0 || line[i - 1] == ' ' || line[i - 1] == '\t')) {
        line.resize(i);
        break;
      }
    }
    out += line + "\n";
  }
  return out;
}

}  // namespace

YamlParams::YamlParams(const std::string& path) : path_(path) {
  std::ifstream f(path);
  if (!f) throw ParamError("cannot read the parameter file " + path);
  const std::string text = "%YAML:1.0\n" + withoutComments(f);
  cv::FileStorage fs;
  try {
    fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  } catch (const cv::Exception& e) {
    const std::string what = e.what();
    throw ParamError(path + " is not a YAML file of parameters: " + what.substr(0, what.find('\n')));
  }
  if (!fs.isOpened()) throw ParamError(path + " is not a YAML file of parameters");
  std::vector<std::pair<std::string, cv::FileNode>> todo{{"", fs.root()}};
  while (!todo.empty()) {
    auto [prefix, node] = todo.back();
    todo.pop_back();
    for (auto it = node.begin(); it != node.end(); ++it) {
      const cv::FileNode n = *it;
      const std::string name = prefix + n.name();
      Value v;
      if (n.isMap()) {
        todo.push_back({name + "/", n});
        continue;
      } else if (n.isInt()) {
        v.kind = Value::Int;
        v.number = static_cast<int>(n);
      } else if (n.isReal()) {
        v.kind = Value::Real;
        v.number = static_cast<double>(n);
      } else if (n.isString()) {
        v.text = static_cast<std::string>(n);
      } else if (n.isSeq()) {
        v.kind = Value::List;
        for (auto e = n.begin(); e != n.end(); ++e) {
          if (!(*e).isInt() && !(*e).isReal()) throw ParamError(path + ": " + name + " must be a list of numbers");
          v.list.push_back(static_cast<double>(*e));
        }
      } else {
        v.kind = Value::String;  // an empty value
      }
      values_[name] = v;
    }
  }
}

const YamlParams::Value* YamlParams::find(const std::string& name) const {
  auto it = values_.find(name);
  return it == values_.end() ? nullptr : &it->second;
}

bool YamlParams::get(const std::string& name, double* value) const {
  const Value* v = find(name);
  if (!v) return false;
  if (v->kind != Value::Int && v->kind != Value::Real) throw ParamError(where() + name + " must be a number");
  *value = v->number;
  return true;
}

bool YamlParams::get(const std::string& name, int* value) const {
  const Value* v = find(name);
  if (!v) return false;
  if (v->kind != Value::Int) throw ParamError(where() + name + " must be an integer");
  *value = static_cast<int>(v->number);
  return true;
}

bool YamlParams::get(const std::string& name, std::string* value) const {
  const Value* v = find(name);
  if (!v) return false;
  if (v->kind != Value::String) throw ParamError(where() + name + " must be a string");
  *value = v->text;
  return true;
}

bool YamlParams::get(const std::string& name, bool* value) const {
  const Value* v = find(name);
  if (!v) return false;
  if (v->kind != Value::String || (v->text != "true" && v->text != "false")) {
    throw ParamError(where() + name + " must be true or false");
  }
  *value = v->text == "true";
  return true;
}

bool YamlParams::get(const std::string& name, std::vector<double>* value) const {
  const Value* v = find(name);
  if (!v) return false;
  if (v->kind != Value::List) throw ParamError(where() + name + " must be a list of numbers");
  *value = v->list;
  return true;
}

std::vector<std::string> YamlParams::names() const {
  std::vector<std::string> out;
  for (const auto& kv : values_) out.push_back(kv.first);
  return out;
}

std::string packageConfig(const std::string& package, const std::string& file) {
  const std::string share = ros::package::getPath(package);
  if (share.empty()) {
    throw ParamError("cannot find the package " + package + " (source devel/setup.bash or the "
                     "install space's setup.bash, or pass --params FILE)");
  }
  return share + "/config/" + file;
}

}  // namespace sos
