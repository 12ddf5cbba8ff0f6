// The settings table's rows: complete (a flag spelled after the name, values, a doc, the three
// functions), parts naming their whole, the defaults they show being the struct's, each row's
// default text reading back, and the hand-written accepted values naming every range the row's
// parser reports — so a limit changed in code and not in the row's text fails here.
#include "slabfarm/render_setting_table.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <string>

namespace slabfarm {
namespace {

std::string flagOf(std::string name) {
  std::replace(name.begin(), name.end(), '_', '-');
  return "--" + name;
}

TEST(RenderSettingTable, RowsAreComplete) {
  std::set<std::string> names;
  for (const RenderSettingDescriptor& row : renderSettingTable()) {
    SCOPED_TRACE(row.name);
    EXPECT_TRUE(names.insert(row.name).second) << "twice";
    ASSERT_TRUE(row.apply != nullptr && row.text != nullptr && row.check != nullptr);
    if (row.partOf != nullptr) {
      const RenderSettingDescriptor* whole = findRenderSetting(row.partOf);
      ASSERT_NE(whole, nullptr);
      EXPECT_EQ(whole->partOf, nullptr);
      EXPECT_EQ(row.flag, nullptr) << "a part has no flag: its whole's flag sets it";
      continue;
    }
    ASSERT_NE(row.flag, nullptr);
    EXPECT_EQ(row.flag, flagOf(row.name));
    ASSERT_NE(row.flagValue, nullptr);
    ASSERT_NE(row.doc, nullptr);
    EXPECT_FALSE(renderSettingValues(row).empty());
  }
  EXPECT_EQ(findRenderSetting("subpixel"), nullptr);
  EXPECT_EQ(findRenderSetting("width")->partOf, std::string("size"));
}

TEST(RenderSettingTable, EveryDefaultReadsBackAndIsValid) {
  const RenderSettings defaults;
  for (const RenderSettingDescriptor& row : renderSettingTable()) {
    RenderSettings s;
    const std::string text = row.text(defaults);
    EXPECT_TRUE(row.apply(s, text).isOk()) << row.name << " " << text;
    EXPECT_EQ(row.text(s), text) << row.name;
    EXPECT_TRUE(row.check(s).isOk()) << row.name;
  }
}

TEST(RenderSettingTable, ShownDefaultsAreTheStructsDefaults) {
  const RenderSettings defaults;
  for (const RenderSettingDescriptor& row : renderSettingTable()) {
    if (row.defaultShown != nullptr) continue;
    EXPECT_EQ(renderSettingDefault(row), row.text(defaults)) << row.name;
  }
  EXPECT_EQ(renderSettingDefault(*findRenderSetting("subpixels")), "4");
  // The two prose defaults say what the struct holds.
  RenderSettings s;
  ASSERT_TRUE(applyRenderSetting(s, "layers", "default").isOk());
  EXPECT_EQ(s.layers, defaults.layers) << "layers' default is 'default'";
  EXPECT_EQ(defaults.camera, "") << "camera's default is the scene's first";
}

TEST(RenderSettingTable, IntegerRowsAcceptExactlyTheirRange) {
  for (const RenderSettingDescriptor& row : renderSettingTable()) {
    if (row.values != nullptr) continue;  // only integer rows take their values from min..max
    SCOPED_TRACE(row.name);
    RenderSettings s;
    const std::string range = "must be " + std::to_string(row.min) + ".." + std::to_string(row.max);
    EXPECT_TRUE(row.apply(s, std::to_string(row.min)).isOk());
    EXPECT_TRUE(row.apply(s, std::to_string(row.max)).isOk());
    EXPECT_EQ(row.apply(s, std::to_string(row.min - 1)).message(), range);
    EXPECT_EQ(row.apply(s, std::to_string(row.max + 1)).message(), range);
  }
}

// Every "must be X" a row's parser or check reports names a range its values text holds.
TEST(RenderSettingTable, ValuesNameEveryRangeTheParserReports) {
  const char* probes[] = {"-1", "0", "0x5", "5x0", "99999999999", "1e60", "-1e60", "nan", "x"};
  for (const RenderSettingDescriptor& row : renderSettingTable()) {
    const std::string values = renderSettingValues(row);
    for (const char* probe : probes) {
      RenderSettings s;
      const std::string reason = row.apply(s, probe).message();
      const size_t at = reason.rfind("must be ");
      if (at == std::string::npos) continue;
      const std::string range = reason.substr(at + 8);
      if (range == "a whole number" || range == "a number" || range == "0 or more" ||
          range.rfind("at most ", 0) == 0)
        continue;  // the value's form, not its range
      EXPECT_NE(values.find(range), std::string::npos)
          << row.name << " " << probe << ": '" << reason << "' but the row's values say '" << values << "'";
    }
  }
}

}  // namespace
}  // namespace slabfarm
