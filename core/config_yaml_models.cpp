// YAML <-> models::QNetworkConfig. Keys mirror the struct fields (models/model_config.h).
#include "core/experiment_config.h"

namespace mdqn::core {

void decode(ConfigReader& r, models::QNetworkConfig& c) {
  r.read_choice("encoder", c.encoder, models::kEncoderKinds);
  r.read("d_model", c.d_model, int_range(1, 65536));
  r.read("head_hidden", c.head_hidden);
  r.read("dueling", c.dueling);
  {
    ConfigReader e = r.child("embedding");
    e.read_choice("kind", c.embedding.kind, {"mlp", "nature_cnn"});
    e.read("hidden", c.embedding.hidden);
    for (int64_t h : c.embedding.hidden)
      if (h < 1) e.add_issue("hidden", "expected a list of integers >= 1, got " + std::to_string(h));
    e.finish();
  }
  for (int64_t h : c.head_hidden)
    if (h < 1) r.add_issue("head_hidden", "expected a list of integers >= 1, got " + std::to_string(h));
  {
    ConfigReader m = r.child("mamba");
    m.read("d_state", c.mamba.d_state, int_range(1, 256));
    m.read("d_conv", c.mamba.d_conv, int_range(1, 64));
    m.read("expand", c.mamba.expand, int_range(1, 64));
    m.read("dt_rank", c.mamba.dt_rank, int_range(0, 65536));
    m.read("dt_min", c.mamba.dt_min, positive());
    m.read("dt_max", c.mamba.dt_max, positive());
    m.read("dt_init_floor", c.mamba.dt_init_floor, positive());
    m.read("conv_bias", c.mamba.conv_bias);
    m.read("bias", c.mamba.bias);
    m.read("n_layers", c.mamba.n_layers, int_range(1, 128));
    if (c.mamba.dt_max < c.mamba.dt_min) m.add_issue("dt_max", "expected dt_max >= dt_min (" + std::to_string(c.mamba.dt_min) + "), got " + std::to_string(c.mamba.dt_max));
    m.finish();
  }
  {
    ConfigReader l = r.child("lstm");
    l.read("hidden", c.lstm.hidden, int_range(0, 65536));
    l.read("num_layers", c.lstm.num_layers, int_range(1, 64));
    l.finish();
  }
  {
    ConfigReader t = r.child("transformer");
    t.read("n_layers", c.transformer.n_layers, int_range(1, 64));
    t.read("n_heads", c.transformer.n_heads, int_range(1, 1024));
    t.read("ffn_mult", c.transformer.ffn_mult, int_range(1, 64));
    t.read("dropout", c.transformer.dropout, in_range(0.0, 0.99));
    t.read("pre_ln", c.transformer.pre_ln);
    if (c.d_model % c.transformer.n_heads != 0)
      t.add_issue("n_heads", "expected a divisor of model.d_model (" + std::to_string(c.d_model) + "), got " +
                                 std::to_string(c.transformer.n_heads));
    t.finish();
  }
}

void emit(YAML::Emitter& out, const models::QNetworkConfig& c) {
  out << YAML::BeginMap;
  out << YAML::Key << "encoder" << YAML::Value << c.encoder;
  out << YAML::Key << "d_model" << YAML::Value << c.d_model;
  out << YAML::Key << "head_hidden" << YAML::Value << YAML::Flow << c.head_hidden;
  out << YAML::Key << "dueling" << YAML::Value << c.dueling;
  out << YAML::Key << "embedding" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "kind" << YAML::Value << c.embedding.kind;
  out << YAML::Key << "hidden" << YAML::Value << YAML::Flow << c.embedding.hidden;
  out << YAML::EndMap;
  out << YAML::Key << "mamba" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "d_state" << YAML::Value << c.mamba.d_state;
  out << YAML::Key << "d_conv" << YAML::Value << c.mamba.d_conv;
  out << YAML::Key << "expand" << YAML::Value << c.mamba.expand;
  out << YAML::Key << "dt_rank" << YAML::Value << c.mamba.dt_rank;
  out << YAML::Key << "dt_min" << YAML::Value << c.mamba.dt_min;
  out << YAML::Key << "dt_max" << YAML::Value << c.mamba.dt_max;
  out << YAML::Key << "dt_init_floor" << YAML::Value << c.mamba.dt_init_floor;
  out << YAML::Key << "conv_bias" << YAML::Value << c.mamba.conv_bias;
  out << YAML::Key << "bias" << YAML::Value << c.mamba.bias;
  out << YAML::Key << "n_layers" << YAML::Value << c.mamba.n_layers;
  out << YAML::EndMap;
  out << YAML::Key << "lstm" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "hidden" << YAML::Value << c.lstm.hidden;
  out << YAML::Key << "num_layers" << YAML::Value << c.lstm.num_layers;
  out << YAML::EndMap;
  out << YAML::Key << "transformer" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "n_layers" << YAML::Value << c.transformer.n_layers;
  out << YAML::Key << "n_heads" << YAML::Value << c.transformer.n_heads;
  out << YAML::Key << "ffn_mult" << YAML::Value << c.transformer.ffn_mult;
  out << YAML::Key << "dropout" << YAML::Value << c.transformer.dropout;
  out << YAML::Key << "pre_ln" << YAML::Value << c.transformer.pre_ln;
  out << YAML::EndMap;
  out << YAML::EndMap;
}

}  // namespace mdqn::core
