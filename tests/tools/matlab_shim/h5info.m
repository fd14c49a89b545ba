function result = h5info(file)
%H5INFO Test stand-in for MATLAB's h5info under GNU Octave (see h5_for_octave.py): the
%   groups, datasets and attributes read_run.m uses, with MATLAB's conventions.
here = fileparts(mfilename('fullpath'));
[status, out] = system(sprintf('%s "%s" info "%s"', python3(), ...
                               fullfile(here, 'h5_for_octave.py'), file));
if status ~= 0, error('h5info:shim', '%s', out); end
eval(out);  % sets result
end

function p = python3()
p = getenv('SKYRELAY_PYTHON3');
if isempty(p), p = 'python3'; end
end
