// model/engine/model_config.h: every size a model file may ask for is bounded before anything is
// allocated (issue 19 item 4), and the error names the field.
#include "model/engine/model_config.h"

#include <gtest/gtest.h>

#include "io/error.h"

namespace partasm::model {
namespace {

TEST(ModelConfig, DefaultsAndThePaperSizesAreValid) {
    EXPECT_NO_THROW(ModelConfig{}.validate());
    EXPECT_NO_THROW(model_config_from_json(to_json(ModelConfig{})));
}

TEST(ModelConfig, HostileSizesAreRefusedAsFormatErrorsNamingTheField) {
    for (const auto& [key, value] :
         std::vector<std::pair<std::string, long long>>{{"points", 1000000},
                                                        {"points", 0},
                                                        {"ff_dim", 1 << 20},
                                                        {"noise_dim", 100000},
                                                        {"d_model", 1 << 16},
                                                        {"layers", 1000},
                                                        {"max_parts", 100000},
                                                        {"decoder_layers", 500}}) {
        nlohmann::json j = to_json(ModelConfig{});
        j[key] = value;
        try {
            model_config_from_json(j);
            FAIL() << key << " " << value;
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::format) << e.what();
            EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
        }
    }
    nlohmann::json j = to_json(ModelConfig{});
    j["points"] = kMaxPoints;
    EXPECT_NO_THROW(model_config_from_json(j));
}

}  // namespace
}  // namespace partasm::model
