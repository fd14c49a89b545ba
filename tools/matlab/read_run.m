function run = read_run(file)
%READ_RUN Load a skyrelay run log (run.h5) into a struct, in MATLAB's conventions.
%   run = read_run('out/run.h5') returns a struct with one field per group of the log
%   (scenario, plan, sim, validation, radio), each holding every dataset of that group,
%   plus:
%     run.<group>.<subgroup>    a subgroup (e.g. run.plan.replans) as a struct of the same kind
%     run.attributes            root attributes (seed, payload, scenario YAML, ...)
%     run.<group>.attributes    the group's attributes (e.g. run.plan.attributes.r_min_bits)
%     run.<group>.units.<name>, run.<group>.description.<name>   per dataset
%
%   Conventions (the log's own are in run.attributes.conventions):
%     - Arrays have samples along rows, as in the log: run.sim.position_m is T x 3 and
%       run.sim.attitude_wxyz T x 4. (h5read alone returns the transpose, 3 x T, because
%       HDF5 stores row-major and MATLAB is column-major.)
%     - GN ids are 1-based rows of run.scenario.gn_position_m, 0 = idle
%       (run.plan.served_gn, run.radio.served_gn). The log stores them 0-based with -1 for
%       idle; every dataset with an index_base attribute is shifted.
%     - Strings are char row vectors.
%
%   Example:
%     r = read_run('out/run.h5');
%     plot(r.sim.position_m(:, 1), r.sim.position_m(:, 2));
%     served = r.radio.served_gn;                 % 0 = idle, k = GN k
%     gn = r.scenario.gn_position_m(served(served > 0), :);
%
%   Every entry of the log is described in tools/run_log_layout.json.

info = h5info(file);
run = struct();
run.file = file;
run.attributes = attributes_of(info.Attributes);
for g = 1:numel(info.Groups)
    group = info.Groups(g);
    run.(leaf_name(group.Name)) = read_group(file, group);
end
end

function s = read_group(file, group)
% One group as a struct: its datasets, attributes, units and descriptions, and each
% subgroup (e.g. /plan/replans) as a nested struct of the same shape.
s = struct();
s.attributes = attributes_of(group.Attributes);
s.units = struct();
s.description = struct();
for d = 1:numel(group.Datasets)
    ds = group.Datasets(d);
    path = [group.Name '/' ds.Name];
    x = h5read(file, path);
    rank = numel(ds.Dataspace.Size);
    if rank > 1
        x = permute(x, rank:-1:1);  % back to the log's row-major shape (T x 3)
    end
    a = attributes_of(ds.Attributes);
    if isfield(a, 'x_FillValue') && isfloat(x)
        x(x == a.x_FillValue) = NaN;  % missing (idle) values; the file holds no NaN
    end
    if isfield(a, 'index_base')
        % 0-based ids with -1 = idle -> 1-based with 0 = idle.
        x = double(x) - double(a.index_base) + 1;
    end
    s.(ds.Name) = x;
    if isfield(a, 'units'), s.units.(ds.Name) = a.units; end
    if isfield(a, 'description'), s.description.(ds.Name) = a.description; end
end
for g = 1:numel(group.Groups)
    sub = group.Groups(g);
    s.(leaf_name(sub.Name)) = read_group(file, sub);
end
end

function name = leaf_name(path)
% '/plan/replans' -> 'replans'
name = path(find(path == '/', 1, 'last') + 1:end);
end

function a = attributes_of(list)
% Attributes as a struct; HDF5's own dimension-scale bookkeeping is left out.
skip = {'CLASS', 'NAME', 'DIMENSION_LIST', 'REFERENCE_LIST'};
a = struct();
for i = 1:numel(list)
    name = list(i).Name;
    if any(strcmp(name, skip)), continue; end
    v = list(i).Value;
    if iscell(v) && numel(v) == 1, v = v{1}; end
    if isstring(v), v = char(v); end
    a.(valid_name(name)) = v;
end
end

function name = valid_name(name)
% A field name as MATLAB's makeValidName gives it (_FillValue -> x_FillValue), spelled out
% because GNU Octave's makeValidName keeps a leading underscore.
name = regexprep(name, '[^A-Za-z0-9_]', '_');
if isempty(name) || ~isletter(name(1)), name = ['x' name]; end
end
