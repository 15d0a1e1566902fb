// Load a tampbt-generated main.xml in BehaviorTree.CPP 4 with every custom node stubbed, read
// each FollowTrajectory's `trajectory` port through tampbt/trajectory.hpp and tick the tree to
// completion.
//
//   tick_main_xml MAIN.xml [--conditions success|failure] [--status ID=SUCCESS|FAILURE]...
//                 [--dump FILE] [--max-ticks N]
//
// The node IDs and their ports come from the <TreeNodesModel> of main.xml and of every file
// it includes, so trees from user templates work too. Stubs are synchronous: actions return
// SUCCESS, conditions SUCCESS (or FAILURE with --conditions failure, which makes every
// fallback run its recovery and motions); --status overrides one ID. PlanConsistent always
// succeeds and writes plan_step=1 and reason="", the outputs the Execute ActionPlan gating
// (`_successIf="plan_step > i"`) reads. FollowTrajectory declares
// BT::InputPort<tampbt::Trajectory>("trajectory") and prints each decoded trajectory; with
// --dump FILE every decoded trajectory is written as exact text (exact_text.hpp), one line
// "<node path>\t<port string, or - for a Trajectory on the blackboard>\t<exact text>", for
// tests that compare with Python bit for bit.
//
// Exit status: 0 the tree returned SUCCESS, 1 it returned FAILURE or was still RUNNING after
// --max-ticks, 2 bad usage or bad input (one "error:" line on stderr naming file and line).
#include <behaviortree_cpp/bt_factory.h>
#include <tampbt/trajectory.hpp>

#include "exact_text.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace
{
/// A user error: printed as one "error:" line, exit status 2.
struct InputError : std::runtime_error
{
  using std::runtime_error::runtime_error;
};

struct PortModel
{
  BT::PortDirection direction;
  std::string name, type, default_value;
  bool has_default = false;
};

struct NodeModel
{
  std::string kind;  // Action, Condition, Decorator, Control, SubTree
  std::vector<PortModel> ports;
};

struct TrajectoryLiteral
{
  std::string file, node_name, value;
  int line;
};

// ------------------------------------------------------------------ a small XML tag scanner
// Enough XML to read the models, the includes and the trajectory attributes of BT.CPP files:
// tags, attributes in ' or " with the five named and the numeric entities, comments,
// processing instructions, CDATA and DOCTYPE skipped. BT.CPP itself parses the trees.

struct Tag
{
  std::string name;
  std::vector<std::pair<std::string, std::string>> attrs;
  std::vector<int> attr_lines;
  int line = 0;
  bool closing = false, self_closing = false;

  const std::string* attr(const std::string& key) const
  {
    for(const auto& [k, v] : attrs)
      if(k == key) return &v;
    return nullptr;
  }
};

void appendUtf8(std::string& out, unsigned long cp)
{
  if(cp < 0x80) out += static_cast<char>(cp);
  else if(cp < 0x800)
  {
    out += static_cast<char>(0xc0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3f));
  }
  else if(cp < 0x10000)
  {
    out += static_cast<char>(0xe0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3f));
    out += static_cast<char>(0x80 | (cp & 0x3f));
  }
  else
  {
    out += static_cast<char>(0xf0 | (cp >> 18));
    out += static_cast<char>(0x80 | ((cp >> 12) & 0x3f));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3f));
    out += static_cast<char>(0x80 | (cp & 0x3f));
  }
}

std::string unescape(const std::string& raw, const std::string& where)
{
  std::string out;
  for(std::size_t i = 0; i < raw.size(); i++)
  {
    if(raw[i] != '&')
    {
      out += raw[i];
      continue;
    }
    const std::size_t semi = raw.find(';', i);
    if(semi == std::string::npos) throw InputError(where + ": '&' without ';' in a value");
    const std::string ent = raw.substr(i + 1, semi - i - 1);
    if(ent == "lt") out += '<';
    else if(ent == "gt") out += '>';
    else if(ent == "amp") out += '&';
    else if(ent == "quot") out += '"';
    else if(ent == "apos") out += '\'';
    else if(ent.size() > 1 && ent[0] == '#')
    {
      const bool hex = ent[1] == 'x' || ent[1] == 'X';
      const std::string digits = ent.substr(hex ? 2 : 1);
      std::size_t used = 0;
      unsigned long cp = 0;
      try
      {
        cp = std::stoul(digits, &used, hex ? 16 : 10);
      }
      catch(const std::exception&)
      {
        used = 0;
      }
      if(digits.empty() || used != digits.size() || cp > 0x10ffff)
        throw InputError(where + ": bad character reference '&" + ent + ";'");
      appendUtf8(out, cp);
    }
    else
      throw InputError(where + ": unknown entity '&" + ent + ";'");
    i = semi;
  }
  return out;
}

std::vector<Tag> scanTags(const std::string& text, const std::string& file)
{
  std::vector<Tag> tags;
  int line = 1;
  std::size_t i = 0;
  const auto advance = [&](std::size_t to) {
    for(; i < to && i < text.size(); i++)
      if(text[i] == '\n') line++;
  };
  const auto skipPast = [&](const char* end, const char* what) {
    const std::size_t at = text.find(end, i);
    if(at == std::string::npos)
      throw InputError(file + ":" + std::to_string(line) + ": unterminated " + what);
    advance(at + std::strlen(end));
  };
  const auto isSpace = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
  const auto isNameChar = [&](char c) { return !isSpace(c) && c != '=' && c != '>' && c != '/'; };
  while(i < text.size())
  {
    if(text[i] != '<')
    {
      advance(i + 1);
      continue;
    }
    if(text.compare(i, 4, "<!--") == 0) { skipPast("-->", "comment"); continue; }
    if(text.compare(i, 9, "<![CDATA[") == 0) { skipPast("]]>", "CDATA section"); continue; }
    if(text.compare(i, 2, "<?") == 0) { skipPast("?>", "processing instruction"); continue; }
    if(text.compare(i, 2, "<!") == 0) { skipPast(">", "declaration"); continue; }
    Tag tag;
    tag.line = line;
    advance(i + 1);
    if(i < text.size() && text[i] == '/')
    {
      tag.closing = true;
      advance(i + 1);
    }
    const std::size_t name_start = i;
    while(i < text.size() && isNameChar(text[i])) advance(i + 1);
    tag.name = text.substr(name_start, i - name_start);
    const std::string where = file + ":" + std::to_string(tag.line);
    if(tag.name.empty()) throw InputError(where + ": a tag without a name");
    while(true)
    {
      while(i < text.size() && isSpace(text[i])) advance(i + 1);
      if(i >= text.size()) throw InputError(where + ": unterminated tag <" + tag.name + ">");
      if(text[i] == '>')
      {
        advance(i + 1);
        break;
      }
      if(text[i] == '/' && i + 1 < text.size() && text[i + 1] == '>')
      {
        tag.self_closing = true;
        advance(i + 2);
        break;
      }
      const std::size_t key_start = i;
      while(i < text.size() && isNameChar(text[i])) advance(i + 1);
      const std::string key = text.substr(key_start, i - key_start);
      while(i < text.size() && isSpace(text[i])) advance(i + 1);
      if(key.empty() || i >= text.size() || text[i] != '=')
        throw InputError(where + ": malformed attribute in <" + tag.name + ">");
      advance(i + 1);
      while(i < text.size() && isSpace(text[i])) advance(i + 1);
      if(i >= text.size() || (text[i] != '"' && text[i] != '\''))
        throw InputError(where + ": attribute '" + key + "' needs a quoted value");
      const char quote = text[i];
      const int value_line = line;
      advance(i + 1);
      const std::size_t end = text.find(quote, i);
      if(end == std::string::npos)
        throw InputError(where + ": unterminated value of attribute '" + key + "'");
      const std::string raw = text.substr(i, end - i);
      advance(end + 1);
      tag.attrs.emplace_back(key, unescape(raw, file + ":" + std::to_string(value_line)));
      tag.attr_lines.push_back(value_line);
    }
    tags.push_back(std::move(tag));
  }
  return tags;
}

// ------------------------------------------------------------------ what the files declare

struct Catalogue
{
  std::map<std::string, NodeModel> models;
  std::vector<TrajectoryLiteral> trajectories;
  std::set<std::string> files;
};

std::string readFile(const fs::path& path)
{
  std::ifstream in(path, std::ios::binary);
  if(!in) throw InputError(path.string() + ": cannot read the file (does it exist?)");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void scanFile(const fs::path& path, Catalogue& cat, const std::string& included_from)
{
  const std::string key = fs::weakly_canonical(path).string();
  if(!cat.files.insert(key).second) return;
  if(!fs::is_regular_file(path))
    throw InputError(included_from.empty()
                         ? path.string() + ": no such file"
                         : included_from + ": included file " + path.string() + " is missing");
  const std::string file = path.string();
  const auto tags = scanTags(readFile(path), file);
  std::vector<std::string> stack;
  NodeModel* model = nullptr;
  for(const Tag& tag : tags)
  {
    const std::string where = file + ":" + std::to_string(tag.line);
    if(tag.closing)
    {
      if(stack.empty() || stack.back() != tag.name)
        throw InputError(where + ": </" + tag.name + "> does not close " +
                         (stack.empty() ? "anything" : "<" + stack.back() + ">"));
      stack.pop_back();
      continue;
    }
    const std::string parent = stack.empty() ? "" : stack.back();
    const std::string grandparent = stack.size() < 2 ? "" : stack[stack.size() - 2];
    if(parent == "TreeNodesModel")
    {
      const std::string* id = tag.attr("ID");
      if(!id) throw InputError(where + ": a <" + tag.name + "> model without ID");
      model = &cat.models[*id];
      if(model->kind.empty()) model->kind = tag.name;
    }
    else if(grandparent == "TreeNodesModel" && model)
    {
      BT::PortDirection dir;
      if(tag.name == "input_port") dir = BT::PortDirection::INPUT;
      else if(tag.name == "output_port") dir = BT::PortDirection::OUTPUT;
      else if(tag.name == "inout_port") dir = BT::PortDirection::INOUT;
      else throw InputError(where + ": unknown port element <" + tag.name + ">");
      const std::string* name = tag.attr("name");
      if(!name) throw InputError(where + ": <" + tag.name + "> without name");
      bool known = false;
      for(const auto& p : model->ports) known = known || p.name == *name;
      if(!known)
      {
        PortModel port{ dir, *name, tag.attr("type") ? *tag.attr("type") : "", "", false };
        if(const std::string* d = tag.attr("default"))
        {
          port.default_value = *d;
          port.has_default = true;
        }
        model->ports.push_back(port);
      }
    }
    else if(tag.name == "include")
    {
      const std::string* rel = tag.attr("path");
      if(!rel) throw InputError(where + ": <include> without path");
      if(tag.attr("ros_pkg")) throw InputError(where + ": <include ros_pkg=...> is not supported");
      scanFile(path.parent_path() / *rel, cat, where);
    }
    // a trajectory literal in compact (<FollowTrajectory>) or explicit (<Action ID=...>) form
    const std::string* id = tag.attr("ID");
    if(parent != "TreeNodesModel" &&
       (tag.name == "FollowTrajectory" || (id && *id == "FollowTrajectory")))
    {
      for(std::size_t a = 0; a < tag.attrs.size(); a++)
        if(tag.attrs[a].first == "trajectory" &&
           !BT::TreeNode::isBlackboardPointer(tag.attrs[a].second))
        {
          const std::string* nm = tag.attr("name");
          cat.trajectories.push_back({ file, nm ? *nm : "", tag.attrs[a].second,
                                       tag.attr_lines[a] });
        }
    }
    if(!tag.self_closing) stack.push_back(tag.name);
  }
  if(!stack.empty()) throw InputError(file + ": <" + stack.back() + "> is never closed");
}

// ------------------------------------------------------------------ the stubs

struct Options
{
  std::string main, dump;
  bool conditions_fail = false;
  std::map<std::string, BT::NodeStatus> status;
  long max_ticks = 1000;
};

std::vector<std::string> g_dump;

class FollowTrajectoryStub : public BT::SyncActionNode
{
public:
  FollowTrajectoryStub(const std::string& name, const BT::NodeConfig& config, BT::NodeStatus result)
    : BT::SyncActionNode(name, config), result_(result)
  {}

  static BT::PortsList providedPorts()
  {
    return { BT::InputPort<tampbt::Trajectory>("trajectory", "encoded trajectory (tj1:...)"),
             BT::InputPort<int>("step", 0, "plan step (1-based) the motion belongs to"),
             BT::InputPort<bool>("last", false, "the step's last motion: when it is done, so is the step") };
  }

  BT::NodeStatus tick() override
  {
    // the decoder runs inside getInput, through BT::convertFromString<tampbt::Trajectory>
    const BT::Expected<tampbt::Trajectory> t = getInput<tampbt::Trajectory>("trajectory");
    if(!t) throw BT::RuntimeError(fullPath(), ": ", t.error());
    // the port's text, unless it names a blackboard entry holding a decoded Trajectory
    const auto raw = getInput<std::string>("trajectory");
    std::cout << "FollowTrajectory " << fullPath() << ": " << t->joint_names.size()
              << " joints (" << (t->joint_names.empty() ? "" : t->joint_names.front())
              << (t->joint_names.size() > 1 ? ".." + t->joint_names.back() : "") << "), "
              << t->times.size() << " samples, " << t->duration() << " s, "
              << (!raw                     ? "a tampbt::Trajectory on the blackboard"
                  : t->encode() == *raw    ? "re-encoded identical"
                                           : "re-encoded DIFFERENT")
              << "\n";
    g_dump.push_back(fullPath() + "\t" + (raw ? *raw : "-") + "\t" + tampbt_example::exactText(*t));
    return result_;
  }

private:
  BT::NodeStatus result_;
};

BT::PortsList portsOf(const NodeModel& model)
{
  BT::PortsList ports;
  for(const PortModel& p : model.ports)
  {
    // typed like the model says (the gating scripts compare plan_step as an int)
    auto port = p.type == "int"           ? BT::CreatePort<int>(p.direction, p.name)
           : p.type == "double"      ? BT::CreatePort<double>(p.direction, p.name)
           : p.type == "bool"        ? BT::CreatePort<bool>(p.direction, p.name)
           : p.type == "std::string" ? BT::CreatePort<std::string>(p.direction, p.name)
                                     : BT::CreatePort<BT::AnyTypeAllowed>(p.direction, p.name);
    if(p.has_default) port.second.setDefaultValue(p.default_value);
    ports.insert(port);
  }
  return ports;
}

void registerStubs(BT::BehaviorTreeFactory& factory, const Catalogue& cat, const Options& opt)
{
  const auto statusFor = [&](const std::string& id, BT::NodeStatus dflt) {
    const auto it = opt.status.find(id);
    return it == opt.status.end() ? dflt : it->second;
  };
  for(const auto& [id, model] : cat.models)
  {
    if(model.kind == "SubTree" || factory.builtinNodes().count(id)) continue;
    if(id == "FollowTrajectory")
    {
      const BT::NodeStatus result = statusFor(id, BT::NodeStatus::SUCCESS);
      factory.registerNodeType<FollowTrajectoryStub>(id, result);
    }
    else if(model.kind == "Condition")
    {
      const bool plan_consistent = id == "PlanConsistent";
      const BT::NodeStatus result =
          statusFor(id, opt.conditions_fail && !plan_consistent ? BT::NodeStatus::FAILURE
                                                                : BT::NodeStatus::SUCCESS);
      factory.registerSimpleCondition(
          id,
          [result, plan_consistent, model](BT::TreeNode& self) {
            if(plan_consistent)
              for(const PortModel& p : model.ports)
              {
                if(p.name == "plan_step") self.setOutput("plan_step", 1);
                if(p.name == "reason") self.setOutput("reason", std::string());
              }
            return result;
          },
          portsOf(model));
    }
    else if(model.kind == "Action")
    {
      const BT::NodeStatus result = statusFor(id, BT::NodeStatus::SUCCESS);
      factory.registerSimpleAction(
          id, [result](BT::TreeNode&) { return result; }, portsOf(model));
    }
    else
      throw InputError(opt.main + ": custom " + model.kind + " '" + id +
                       "' in a TreeNodesModel: this example stubs only Actions and Conditions");
  }
}

// long tj1 strings in BT.CPP's own messages, shortened to keep the error on one short line
std::string shorten(const std::string& msg)
{
  static const std::regex long_value("tj1:[A-Za-z0-9+/=]{24,}");
  std::string out = std::regex_replace(msg, long_value, "tj1:...");
  for(char& c : out)
    if(c == '\n') c = ' ';
  return out;
}

Options parseArgs(int argc, char** argv)
{
  Options opt;
  const std::string usage =
      "usage: tick_main_xml MAIN.xml [--conditions success|failure] "
      "[--status ID=SUCCESS|FAILURE]... [--dump FILE] [--max-ticks N]";
  for(int i = 1; i < argc; i++)
  {
    const std::string arg = argv[i];
    const auto value = [&]() -> std::string {
      if(i + 1 >= argc) throw InputError(arg + " needs a value (" + usage + ")");
      return argv[++i];
    };
    if(arg == "--conditions")
    {
      const std::string v = value();
      if(v != "success" && v != "failure")
        throw InputError("--conditions " + v + ": use success or failure");
      opt.conditions_fail = v == "failure";
    }
    else if(arg == "--status")
    {
      const std::string v = value();
      const std::size_t eq = v.find('=');
      const std::string s = eq == std::string::npos ? "" : v.substr(eq + 1);
      if(eq == std::string::npos || (s != "SUCCESS" && s != "FAILURE"))
        throw InputError("--status " + v + ": use ID=SUCCESS or ID=FAILURE");
      opt.status[v.substr(0, eq)] =
          s == "SUCCESS" ? BT::NodeStatus::SUCCESS : BT::NodeStatus::FAILURE;
    }
    else if(arg == "--dump")
      opt.dump = value();
    else if(arg == "--max-ticks")
    {
      const std::string v = value();
      char* end = nullptr;
      opt.max_ticks = std::strtol(v.c_str(), &end, 10);
      if(v.empty() || *end != '\0' || opt.max_ticks < 1)
        throw InputError("--max-ticks " + v + ": use a positive integer");
    }
    else if(arg == "-h" || arg == "--help")
    {
      std::cout << usage << "\n";
      std::exit(0);
    }
    else if(!arg.empty() && arg[0] == '-')
      throw InputError("unknown option " + arg + " (" + usage + ")");
    else if(opt.main.empty())
      opt.main = arg;
    else
      throw InputError("one MAIN.xml only, got also " + arg + " (" + usage + ")");
  }
  if(opt.main.empty()) throw InputError("no MAIN.xml given (" + usage + ")");
  return opt;
}

void writeDump(const std::string& path)
{
  // a temporary file renamed into place: a failed run leaves no half-written dump
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    for(const std::string& line : g_dump) out << line << "\n";
    if(!out.flush()) throw InputError(path + ": cannot write the dump file");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if(ec) throw InputError(path + ": cannot write the dump file (" + ec.message() + ")");
}
}  // namespace

int main(int argc, char** argv)
{
  try
  {
    const Options opt = parseArgs(argc, argv);
    Catalogue cat;
    scanFile(opt.main, cat, "");
    // every trajectory literal decoded before loading: a bad one is reported with its file
    // and line (BT.CPP's own load-time check would name neither, nor the decoder's reason)
    for(const TrajectoryLiteral& lit : cat.trajectories)
    {
      try
      {
        (void)tampbt::decode(lit.value);
      }
      catch(const std::runtime_error& e)
      {
        throw InputError(lit.file + ":" + std::to_string(lit.line) + ": FollowTrajectory '" +
                         lit.node_name + "': " + e.what() +
                         " (fix: regenerate the trees with tampbt plan)");
      }
    }
    BT::BehaviorTreeFactory factory;
    registerStubs(factory, cat, opt);
    BT::Tree tree;
    try
    {
      tree = factory.createTreeFromFile(fs::absolute(opt.main));
    }
    catch(const std::exception& e)
    {
      throw InputError(opt.main + ": BehaviorTree.CPP cannot load the tree: " + shorten(e.what()));
    }
    BT::NodeStatus status = BT::NodeStatus::IDLE;
    long ticks = 0;
    while(ticks < opt.max_ticks && status != BT::NodeStatus::SUCCESS &&
          status != BT::NodeStatus::FAILURE)
    {
      status = tree.tickOnce();
      ticks++;
    }
    std::cout << "tree " << opt.main << ": " << BT::toStr(status) << " after " << ticks
              << (ticks == 1 ? " tick, " : " ticks, ") << g_dump.size()
              << " trajectories decoded\n";
    if(!opt.dump.empty()) writeDump(opt.dump);
    return status == BT::NodeStatus::SUCCESS ? 0 : 1;
  }
  catch(const InputError& e)
  {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  catch(const std::exception& e)
  {
    // a node threw while ticking (e.g. a port it needs is missing): still one line
    std::cerr << "error: " << shorten(e.what()) << "\n";
    return 2;
  }
}
